// libFuzzer target: the glTF loader on arbitrary bytes, as a .gltf or a .glb file
// (MRCS_FUZZ_EXTENSION). Only mrcs::Error may come out; any other exception, crash, leak or
// undefined behaviour is a finding. The input lives in a private temporary folder, next to copies
// of the scenes' .bin files, so the seeds from scenes/ reach the loader's own checks; it is also
// the working folder, so relative URIs never leave it (scripts/fuzz.sh passes absolute paths).
#include "mrcs/gltf_loader.h"

#include "fuzz_input.h"

#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

void add_scene_buffers(const fs::path& folder) {
    for (const auto& entry : fs::directory_iterator(MRCS_SCENES_DIR))
        if (entry.path().extension() == ".bin") fs::copy_file(entry.path(), folder / entry.path().filename());
    fs::current_path(folder);  // tinygltf also looks for a URI's file in the working folder
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const fs::path& folder = mrcs::fuzz::input_folder("gltf", add_scene_buffers);
    const std::string path = mrcs::fuzz::write_input(folder, "input" MRCS_FUZZ_EXTENSION, data, size);
    try {
        std::vector<std::string> warnings;
        mrcs::load_gltf(path, &warnings);
    } catch (const mrcs::Error&) {
    }
    return 0;
}
