// What every fuzz target does with its input: write it to one file in a private temporary folder
// (made on first use, removed when the target exits) for mrcs to read back.
#pragma once

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

namespace mrcs::fuzz {

// The folder, named after `target`; `prepare` runs once when it is made.
inline const std::filesystem::path& input_folder(const char* target,
                                                 const std::function<void(const std::filesystem::path&)>& prepare) {
    static const std::filesystem::path path = [&] {
        std::string name = (std::filesystem::temp_directory_path() / ("mrcs_fuzz_" + std::string(target) + "_XXXXXX")).string();
        if (!mkdtemp(name.data())) std::abort();
        prepare(name);
        return std::filesystem::path(name);
    }();
    static const struct Cleanup {
        ~Cleanup() {
            std::error_code ec;
            std::filesystem::remove_all(path, ec);
        }
    } cleanup;
    return path;
}

// Writes the input as `file` in the folder; returns its path.
inline std::string write_input(const std::filesystem::path& folder, const char* file, const uint8_t* data, size_t size) {
    const std::string path = (folder / file).string();
    std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data),
                                                                  static_cast<std::streamsize>(size));
    return path;
}

}  // namespace mrcs::fuzz
