// libFuzzer target: the image reading `mrcs compare` does (read_image, read_image_layer) on
// arbitrary bytes. The file is named .exr, the format mrcs writes; OpenImageIO falls back to every
// other format it knows by content. Only mrcs::Error may come out.
#include "mrcs/image_io.h"

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

namespace fs = std::filesystem;

const fs::path& folder() {
    static const fs::path path = [] {
        std::string name = (fs::temp_directory_path() / "mrcs_fuzz_image_XXXXXX").string();
        if (!mkdtemp(name.data())) std::abort();
        return fs::path(name);
    }();
    static const struct Cleanup {
        ~Cleanup() {
            std::error_code ec;
            fs::remove_all(path, ec);
        }
    } cleanup;
    return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = (folder() / "input.exr").string();
    std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data),
                                                                  static_cast<std::streamsize>(size));
    try {
        mrcs::read_image(path);
        mrcs::read_image_layer(path, "emission");
    } catch (const mrcs::Error&) {
    }
    return 0;
}
