#include "mrcs/npy.h"

#include "mrcs/common.h"
#include "mrcs/image_io.h"

#include <fstream>

namespace mrcs {

std::string npy_header(const std::vector<size_t>& shape) {
    std::string dict = "{'descr': '<f4', 'fortran_order': False, 'shape': (";
    for (size_t i = 0; i < shape.size(); ++i) dict += std::to_string(shape[i]) + (shape.size() == 1 || i + 1 < shape.size() ? ", " : "");
    dict += "), }";
    const size_t unpadded = 10 + dict.size() + 1;
    dict += std::string((64 - unpadded % 64) % 64, ' ') + "\n";
    std::string header = "\x93NUMPY";
    header += '\x01';
    header += '\x00';
    header += static_cast<char>(dict.size() & 0xff);
    header += static_cast<char>(dict.size() >> 8);
    return header + dict;
}

void write_npy(const std::string& path, const std::vector<size_t>& shape,
               const std::function<void(const std::function<void(const float*, size_t)>&)>& write_rows) {
    size_t expected = 1;
    for (size_t s : shape) expected *= s;
    write_atomically(path, [&](const std::string& tmp) {
        std::ofstream out(tmp, std::ios::binary);
        const std::string header = npy_header(shape);
        out.write(header.data(), static_cast<std::streamsize>(header.size()));
        size_t written = 0;
        write_rows([&](const float* data, size_t count) {
            out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(count * sizeof(float)));
            written += count;
        });
        if (written != expected) throw Error(path + ": internal: wrote " + std::to_string(written) + " of " + std::to_string(expected) + " values");
        if (!out.flush()) throw Error(path + ": cannot write (disk full?)");
    });
}

}  // namespace mrcs
