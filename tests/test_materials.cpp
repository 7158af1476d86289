// --materials: the lambert reading renders what mrcs rendered before glTF materials.
#include "command_line.h"
#include "test_scenes.h"

#include "mrcs/image_io.h"

#include <cstring>

using namespace mrcs;

namespace {

// FNV-1a over the bytes of the image's floats.
uint64_t pixel_hash(const Image& image) {
    uint64_t h = 1469598103934665603ull;
    for (const Color& c : image.pixels) {
        unsigned char b[sizeof(Color)];
        std::memcpy(b, &c, sizeof(Color));
        for (unsigned char x : b) h = (h ^ x) * 1099511628211ull;
    }
    return h;
}

uint64_t render_hash(const std::string& args) {
    const std::string dir = test::out_dir("Materials");
    const test::RunResult r = test::run_mrcs("render " + test::scene_path("cornell_box") + " --width 20 --height 20 " + args +
                                                 " -o " + dir + "/out.exr --threads 2",
                                             dir);
    EXPECT_EQ(r.status, 0) << r.err;
    return pixel_hash(read_image(dir + "/out.exr"));
}

}  // namespace

// The hashes were computed at main's 0da5e4e, before glTF materials, with the same commands less
// --materials lambert.
TEST(Materials, LambertRendersTheBytesItRenderedBefore) {
    EXPECT_EQ(render_hash("--method full --area-samples 16 --hemicube 4"), 14267079262856863988ull);
    EXPECT_EQ(render_hash("--method path --spp 4 --max-bounces 2"), 2222000928573190255ull);
}
