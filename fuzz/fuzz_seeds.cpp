// Writes the fuzzers' seed corpus into OUT/{gltf,glb,image}: glTF files as the tests write them
// (tests/gltf_writer.h), in both containers, EXRs with the layers mrcs writes and a PNG, and of
// each a truncated copy and one with a byte flipped, where parsers' bounds checks live.
#include "mrcs/image_io.h"

#include "gltf_writer.h"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>

namespace {

namespace fs = std::filesystem;

std::string read_bytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The file, a copy cut at 60 percent and a copy with one byte of its second half flipped.
void add_seed(const fs::path& folder, const std::string& name, const std::string& bytes) {
    std::ofstream(folder / name, std::ios::binary) << bytes;
    std::ofstream(folder / ("truncated_" + name), std::ios::binary) << bytes.substr(0, bytes.size() * 3 / 5);
    std::string flipped = bytes;
    if (!flipped.empty()) flipped[flipped.size() * 3 / 4] ^= 0x5a;
    std::ofstream(folder / ("flipped_" + name), std::ios::binary) << flipped;
}

std::vector<std::pair<std::string, mrcs::test::GltfWriter>> scenes() {
    using mrcs::test::GltfWriter;
    std::vector<std::pair<std::string, GltfWriter>> out;
    out.emplace_back("lit_quad", mrcs::test::lit_quad());
    GltfWriter lights = mrcs::test::lit_quad();
    lights.light({{"type", "point"}, {"color", {1, 0.5, 0.5}}, {"intensity", 4}}, {{"translation", {1, 2, 3}}});
    lights.light({{"type", "spot"}, {"intensity", 2}, {"spot", {{"innerConeAngle", 0.2}, {"outerConeAngle", 0.5}}}},
                 {{"rotation", {0, 0.7071, 0, 0.7071}}});
    out.emplace_back("lights", lights);
    GltfWriter hierarchy = mrcs::test::lit_quad();
    const int child = hierarchy.mesh(mrcs::test::kQuad, hierarchy.indices(std::vector<uint8_t>{0, 1, 2, 0, 2, 3}), 0,
                                     {{"scale", {2, 2, 2}}}, false);
    hierarchy.add_node({{"children", {child}}, {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 10, 0, 0, 1}}});
    out.emplace_back("hierarchy", hierarchy);
    return out;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::cerr << "usage: fuzz_seeds OUT\n";
        return 2;
    }
    const fs::path out(argv[1]);
    for (const char* sub : {"gltf", "glb", "image"}) fs::create_directories(out / sub);
    for (auto& [name, writer] : scenes()) {
        add_seed(out / "gltf", name + ".gltf", read_bytes(writer.write("fuzz_seed_" + name)));
        add_seed(out / "glb", name + ".glb", read_bytes(writer.write_glb("fuzz_seed_" + name)));
    }
    mrcs::Image image(6, 4, mrcs::Color(0.25f, 0.5f, 1.0f));
    image.at(1, 2) = mrcs::Color(3.0f, 0.0f, 0.125f);
    const mrcs::ImageLayer emission{"emission", 3, std::vector<float>(6 * 4 * 3, 0.5f)};
    const mrcs::ImageLayer depth{"depth", 1, std::vector<float>(6 * 4, 2.0f)};
    const fs::path scratch = fs::temp_directory_path() / "mrcs_fuzz_seed_image";
    for (const auto& [name, layers] : {std::pair<std::string, std::vector<mrcs::ImageLayer>>{"plain", {}},
                                       {"layers", {emission, depth}}}) {
        mrcs::write_exr(scratch.string() + ".exr", image, layers);
        add_seed(out / "image", name + ".exr", read_bytes(scratch.string() + ".exr"));
    }
    mrcs::write_preview_png(scratch.string() + ".png", image, 0.0f);
    add_seed(out / "image", "preview.png", read_bytes(scratch.string() + ".png"));
    return 0;
}
