// libFuzzer target: the glTF loader on arbitrary bytes, as a .gltf or a .glb file
// (MRCS_FUZZ_EXTENSION). Only mrcs::Error may come out; any other exception, crash, leak or
// undefined behaviour is a finding. The input lives in a private temporary folder, next to copies
// of the scenes' .bin files, so the seeds from scenes/ reach the loader's own checks; it is also
// the working folder, so relative URIs never leave it (scripts/fuzz.sh passes absolute paths).
#include "mrcs/gltf_loader.h"

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

namespace fs = std::filesystem;

fs::path make_folder() {
    std::string name = (fs::temp_directory_path() / "mrcs_fuzz_gltf_XXXXXX").string();
    if (!mkdtemp(name.data())) std::abort();
    for (const auto& entry : fs::directory_iterator(MRCS_SCENES_DIR))
        if (entry.path().extension() == ".bin") fs::copy_file(entry.path(), fs::path(name) / entry.path().filename());
    fs::current_path(name);  // tinygltf also looks for a URI's file in the working folder
    return name;
}

const fs::path& folder() {
    static const fs::path path = make_folder();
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
    const std::string path = (folder() / ("input" MRCS_FUZZ_EXTENSION)).string();
    std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data),
                                                                  static_cast<std::streamsize>(size));
    try {
        std::vector<std::string> warnings;
        mrcs::load_gltf(path, &warnings);
    } catch (const mrcs::Error&) {
    }
    return 0;
}
