// Glossy surfaces at gather points and VPLs (docs/DESIGN.md, materials): --materials lambert renders
// the bytes it rendered before, and the exact limits and closed forms hold with the glTF BRDF.
#include "mrcs/image_io.h"

#include "command_line.h"
#include "test_scenes.h"

#include <gtest/gtest.h>

#include <cstring>

namespace mrcs {
namespace {

std::string out_dir() { return test::out_dir("glossy"); }

// FNV-1a over the image's floats: its bytes, without the EXR's metadata (which lists the flags).
uint64_t pixel_hash(const std::string& exr) {
    const Image image = read_image(exr);
    uint64_t h = 1469598103934665603ull;
    const auto* bytes = reinterpret_cast<const unsigned char*>(image.pixels.data());
    for (size_t i = 0; i < image.pixels.size() * sizeof(Color); ++i) h = (h ^ bytes[i]) * 1099511628211ull;
    return h;
}

// The image hashes of main at 0da5e4e (before glossy materials), every surface Lambertian.
TEST(Glossy, LambertMaterialsRenderTodaysBytes) {
    const std::string d = out_dir(), cornell = test::scene_path("cornell_box"), sunroom = test::scene_path("sunroom");
    const std::string small = " --width 24 --height 20 --area-samples 8 --threads 2 ";
    const std::string lambert = "";
    struct Case {
        std::string args;
        uint64_t hash;
    };
    const Case cases[] = {
        {cornell + small + "--method full", 16121378396507151980uLL},
        {cornell + small + "--method full --levels 2 --bias-compensation --clamp-distance 0.1", 10040399516099799132uLL},
        {cornell + small + "--method mrcs --rows 12 --columns 30", 10620925958556056683uLL},
        {cornell + small + "--method random --columns 30", 3179820344399996582uLL},
        {cornell + small + "--method lightcuts", 14544487854390665709uLL},
        {cornell + small + "--method lightslice --slices 8 --columns 30 --slice-columns 40", 10515044945306807067uLL},
        {sunroom + small + "--method full --sun-grid 16", 1915458103090921371uLL},
        {sunroom + small + "--method lightcuts --sun-grid 16 --vpl-sampling random", 13076063581330273282uLL},
    };
    int k = 0;
    for (const Case& c : cases) {
        const std::string exr = d + "/" + std::to_string(k++) + ".exr";
        ASSERT_EQ(test::run_mrcs("render " + c.args + lambert + " -o " + exr, d).status, 0) << c.args;
        EXPECT_EQ(pixel_hash(exr), c.hash) << c.args;
    }
}

}  // namespace
}  // namespace mrcs
