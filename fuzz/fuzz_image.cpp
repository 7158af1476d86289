// libFuzzer target: the image reading `mrcs compare` does (read_image, read_image_layer) on
// arbitrary bytes. The file is named .exr, the format mrcs writes; OpenImageIO falls back to every
// other format it knows by content. Only mrcs::Error may come out.
#include "mrcs/image_io.h"

#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path =
        mrcs::fuzz::write_input(mrcs::fuzz::input_folder("image", [](const std::filesystem::path&) {}), "input.exr",
                                data, size);
    try {
        mrcs::read_image(path);
        mrcs::read_image_layer(path, "emission");
    } catch (const mrcs::Error&) {
    }
    return 0;
}
