#include "mrcs/pixel_blocks.h"

#include "mrcs/common.h"

#include <algorithm>

namespace mrcs {

uint32_t PixelBlock::uniform_pixel(int image_width, Rng& rng) const {
    // y, then x: the order GCC evaluated the arguments of the draw that MRCS's row pixels were
    // made with before, so that they stay the same.
    const int y = y0 + static_cast<int>(rng.below(height()));
    const int x = x0 + static_cast<int>(rng.below(width()));
    return static_cast<uint32_t>(y) * image_width + x;
}

void check_block_count(int width, int height, int count, const std::string& flag) {
    if (count < 1) throw UsageError(flag + " must be at least 1");
    if (static_cast<int64_t>(count) > static_cast<int64_t>(width) * height)
        throw UsageError(flag + " " + std::to_string(count) + " exceeds the " + std::to_string(width) + "x" +
                         std::to_string(height) + " = " + std::to_string(static_cast<int64_t>(width) * height) +
                         " pixels");
}

std::vector<PixelBlock> make_block_grid(int width, int height, int count, const std::string& flag) {
    check_block_count(width, height, count, flag);
    int bands = static_cast<int>(std::lround(std::sqrt(static_cast<double>(count) * height / width)));
    bands = std::clamp(bands, 1, std::min(count, height));
    // Keep every block at least one pixel wide.
    while ((count + bands - 1) / bands > width) ++bands;
    std::vector<PixelBlock> blocks;
    for (int b = 0; b < bands; ++b) {
        const int in_band = count / bands + (b < count % bands ? 1 : 0);
        const int y0 = b * height / bands, y1 = (b + 1) * height / bands;
        for (int i = 0; i < in_band; ++i) blocks.push_back({i * width / in_band, y0, (i + 1) * width / in_band, y1});
    }
    return blocks;
}

std::vector<uint32_t> stratified_pixels(int width, int height, int count, uint64_t seed, const std::string& flag) {
    const std::vector<PixelBlock> blocks = make_block_grid(width, height, count, flag);
    std::vector<uint32_t> pixels;
    pixels.reserve(blocks.size());
    for (size_t i = 0; i < blocks.size(); ++i) {
        // A stream of its own: with the MRCS seed equal to the pixel seed, MRCS's row pixels must not
        // be the reference's pixels.
        Rng rng(hash_key(seed, 0x5a3b1e, i));
        pixels.push_back(blocks[i].uniform_pixel(width, rng));
    }
    return pixels;
}

}  // namespace mrcs
