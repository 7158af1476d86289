// Image files: what read_image reads, and what it refuses before it allocates.
#include "mrcs/image_io.h"

#include <OpenImageIO/imageio.h>

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <vector>

namespace mrcs {
namespace {

std::string test_path(const std::string& name) {
    const auto folder = std::filesystem::temp_directory_path() / "mrcs_tests" / "image_io";
    std::filesystem::create_directories(folder);
    return (folder / name).string();
}

// Writes a 4x3 RGB image whose every value differs, stored as `formats` (one per channel).
std::vector<float> write_test_image(const std::string& path, const std::vector<OIIO::TypeDesc>& formats) {
    OIIO::ImageSpec spec(4, 3, 3, formats[0]);
    spec.channelformats = formats;
    std::vector<float> values(4 * 3 * 3);
    for (size_t k = 0; k < values.size(); ++k) values[k] = static_cast<float>(k + 1) / 64.0f;  // exact in half and float
    auto out = OIIO::ImageOutput::create(path);
    EXPECT_TRUE(out && out->open(path, spec)) << OIIO::geterror();
    EXPECT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, values.data())) << out->geterror();
    out->close();
    return values;
}

// read_layers gives back what write_exr wrote, layer by layer, and names other channels as they are.
TEST(ImageIo, ReadLayersGivesBackWriteExrsLayersAndOtherChannelsByName) {
    const std::string path = test_path("layers.exr");
    Image image(4, 3);
    ImageLayer emission{"emission", 3, std::vector<float>(4 * 3 * 3)}, depth{"depth", 1, std::vector<float>(4 * 3)};
    for (size_t p = 0; p < image.pixels.size(); ++p) {
        image.pixels[p] = Color(p, p + 0.25f, p + 0.5f);
        for (int c = 0; c < 3; ++c) emission.data[3 * p + c] = -static_cast<float>(p) - c;
        depth.data[p] = 100.0f + p;
    }
    write_exr(path, image, {emission, depth});
    const ImageLayers read = read_layers(path);
    EXPECT_EQ(read.width, 4);
    EXPECT_EQ(read.height, 3);
    const auto by_name = [](const std::vector<ImageLayer>& layers) {
        std::map<std::string, std::pair<int, std::vector<float>>> named;
        for (const ImageLayer& l : layers) named[l.name] = {l.channels, l.data};
        return named;
    };
    const ImageLayer rgb{"RGB", 3, std::vector<float>(&image.pixels[0][0], &image.pixels[0][0] + 4 * 3 * 3)};
    EXPECT_EQ(by_name(read.layers), by_name({rgb, emission, depth}));

    // Another tool's channels: alpha, a two-channel layer, a layer of one.
    const std::string other = test_path("other_channels.exr");
    OIIO::ImageSpec spec(2, 1, 7, OIIO::TypeDesc::FLOAT);
    spec.channelnames = {"R", "G", "B", "A", "motion.X", "motion.Y", "mask.V"};
    const std::vector<float> values = {1, 2, 3, 4, 5, 6, 7, 11, 12, 13, 14, 15, 16, 17};
    auto out = OIIO::ImageOutput::create(other);
    ASSERT_TRUE(out && out->open(other, spec)) << OIIO::geterror();
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, values.data())) << out->geterror();
    out->close();
    EXPECT_EQ(by_name(read_layers(other).layers),
              by_name({{"RGB", 3, {1, 2, 3, 11, 12, 13}}, {"A", 1, {4, 14}}, {"motion.X", 1, {5, 15}},
                       {"motion.Y", 1, {6, 16}}, {"mask", 1, {7, 17}}}));
}

// Channels stored as half and float side by side, as EXRs from other tools often are.
TEST(ImageIo, AnExrWithChannelsOfDifferentFormatsReadsBackExactly) {
    const std::string path = test_path("mixed_formats.exr");
    const std::vector<float> values =
        write_test_image(path, {OIIO::TypeDesc::HALF, OIIO::TypeDesc::FLOAT, OIIO::TypeDesc::HALF});
    const Image image = read_image(path);
    ASSERT_EQ(image.width, 4);
    ASSERT_EQ(image.height, 3);
    for (size_t p = 0; p < image.pixels.size(); ++p)
        for (int c = 0; c < 3; ++c) EXPECT_EQ(image.pixels[p][c], values[3 * p + c]) << "pixel " << p << ", channel " << c;
}

// A tiled file whose edge tiles stick out of the image, read in one call over the whole of it.
TEST(ImageIo, ATiledExrWithPartialEdgeTilesReadsBackExactly) {
    const std::string path = test_path("tiled.exr");
    OIIO::ImageSpec spec(37, 23, 3, OIIO::TypeDesc::HALF);
    spec.tile_width = spec.tile_height = 16;
    std::vector<float> values(37 * 23 * 3);
    for (size_t k = 0; k < values.size(); ++k) values[k] = static_cast<float>(k % 97) / 32.0f;  // exact in half
    auto out = OIIO::ImageOutput::create(path);
    ASSERT_TRUE(out && out->open(path, spec)) << OIIO::geterror();
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, values.data())) << out->geterror();
    out->close();
    const Image image = read_image(path);
    ASSERT_EQ(image.width, 37);
    ASSERT_EQ(image.height, 23);
    for (size_t p = 0; p < image.pixels.size(); ++p)
        for (int c = 0; c < 3; ++c) EXPECT_EQ(image.pixels[p][c], values[3 * p + c]) << "pixel " << p << ", channel " << c;
}

// TIFF allows RowsPerStrip above the height (one strip holds the image). OpenImageIO 2.4 reads in
// chunks of it and decodes into a strip's buffer: at 2^31 - 1, as a fuzzed file had it, its
// read_image loops for ever and its converting read allocates 25 GB. Named .exr, the file is read
// by content, as the fuzzer's was.
std::string tiff_with_rows_per_strip(uint32_t rows, const std::vector<OIIO::TypeDesc>& formats, std::vector<float>& written) {
    const std::string tiff = test_path("rows_per_strip.tif");
    written = write_test_image(tiff, formats);
    std::ifstream in(tiff, std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(std::string(bytes.data(), 2), "II");  // little-endian TIFF
    auto u16 = [&](size_t at) { uint16_t v; std::memcpy(&v, &bytes[at], 2); return v; };
    uint32_t directory;
    std::memcpy(&directory, &bytes[4], 4);
    bool patched = false;
    for (uint16_t e = 0; e < u16(directory); ++e) {
        const size_t entry = directory + 2 + 12 * e;
        if (u16(entry) != 278) continue;  // RowsPerStrip: one SHORT or LONG
        const uint16_t long_type = 4;
        std::memcpy(&bytes[entry + 2], &long_type, 2);
        std::memcpy(&bytes[entry + 8], &rows, 4);
        patched = true;
    }
    EXPECT_TRUE(patched);
    const std::string path = test_path("rows_per_strip_" + std::to_string(rows) + ".exr");
    std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return path;
}

TEST(ImageIo, ATiffWithMoreRowsPerStripThanItsHeightIsReadOrRefusedWithoutHanging) {
    const std::vector<OIIO::TypeDesc> uint16(3, OIIO::TypeDesc::UINT16);
    std::vector<float> written;
    // 1000 rows of 4 RGB 16-bit pixels in a strip: 24 kB, read as usual.
    const Image image = read_image(tiff_with_rows_per_strip(1000, uint16, written));
    ASSERT_EQ(image.width, 4);
    ASSERT_EQ(image.height, 3);
    for (size_t p = 0; p < image.pixels.size(); ++p)
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(image.pixels[p][c], written[3 * p + c], 0.5f / 65535.0f) << "pixel " << p << ", channel " << c;
    // 2^31 - 1 rows: 51.5 GB, refused before OpenImageIO allocates it.
    ASSERT_EQ(setenv("MRCS_MAX_MEMORY", "1e9", 1), 0);
    const std::string path = tiff_with_rows_per_strip(0x7fffffff, uint16, written);
    try {
        read_image(path);
        ADD_FAILURE() << "read strips of 2^31 rows";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()), path + ": its TIFF strips of 2147483647 rows (RowsPerStrip) in a 4x3 image need "
                                                "51.5 GB, more than the 1 GB of memory available");
    }
    unsetenv("MRCS_MAX_MEMORY");
}

// An EXR holds an offset and a header of 8 bytes at least for every chunk: a header claiming more
// chunks than the file has room for is refused before OpenEXR visits them. Whole files of a constant
// colour, the most compressible, read in every compression (but DWAA and DWAB, which Debian's OpenEXR
// 3.1 core reader cannot read at all).
TEST(ImageIo, AnExrClaimingMoreChunksThanItsFileHoldsIsRefused) {
    std::string path;
    for (const char* compression : {"zips", "zip", "piz", "pxr24", "b44", "rle", "none"}) {
        path = test_path(std::string("tall_") + compression + ".exr");
        OIIO::ImageSpec spec(4, 5000, 3, OIIO::TypeDesc::HALF);
        spec.attribute("compression", compression);
        const std::vector<float> values(4 * 5000 * 3, 0.5f);
        auto out = OIIO::ImageOutput::create(path);
        ASSERT_TRUE(out && out->open(path, spec)) << OIIO::geterror();
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, values.data())) << out->geterror();
        out->close();
        EXPECT_EQ(read_image(path).height, 5000) << compression;
    }
    // The last, uncompressed: a scanline a chunk.
    const std::string cut = test_path("tall_cut.exr");
    {
        std::ifstream in(path, std::ios::binary);
        std::vector<char> bytes(std::istreambuf_iterator<char>(in), {});
        bytes.resize(1000);
        std::ofstream(cut, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    }
    try {
        read_image(cut);
        ADD_FAILURE() << "read 5000 chunks from 1000 bytes";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()), cut + ": its header claims a 4x5000 image in 5000 chunks, which need 80 kB of "
                                               "the file at least; the file has 1 kB (truncated or corrupt)");
    }
}

// A corrupt header can claim any size; the check is the same for an honest one too big for the
// memory, here made small with MRCS_MAX_MEMORY.
TEST(ImageIo, AnImageTooBigForTheMemoryIsRefusedBeforeItIsRead) {
    const std::string path = test_path("image_64x64.exr");
    write_exr(path, Image(64, 64, Color(0.5f)));
    EXPECT_EQ(read_image(path).width, 64);
    ASSERT_EQ(setenv("MRCS_MAX_MEMORY", "10000", 1), 0);  // 64 x 64 x (3 floats as stored, 3 as read, a Color)
    try {
        read_image(path);
        ADD_FAILURE() << "read past the memory available";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(path + ": reading this 64x64 image of 3 channels needs 147 kB, more than "
                                                    "the 10 kB of memory available"),
                  std::string::npos)
            << e.what();
    }
    unsetenv("MRCS_MAX_MEMORY");
}

}  // namespace
}  // namespace mrcs
