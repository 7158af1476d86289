// NumPy .npy files (format 1.0, little-endian float32, C order), written atomically.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace mrcs {

// The header of a float32 array of the given shape, padded to a multiple of 64 bytes.
std::string npy_header(const std::vector<size_t>& shape);

// Writes `shape` floats produced in order by write_rows, which receives a sink to call with
// consecutive chunks of the data (so a large array need not sit in memory twice).
void write_npy(const std::string& path, const std::vector<size_t>& shape,
               const std::function<void(const std::function<void(const float*, size_t)>&)>& write_rows);

}  // namespace mrcs
