// The image cut into near-square blocks of pixels: MRCS's row blocks (docs/DESIGN.md section 4.1)
// and the cells of a sparse reference's stratified pixel sample (section 15).
#pragma once

#include "mrcs/rng.h"

#include <string>
#include <vector>

namespace mrcs {

struct PixelBlock {
    int x0, y0, x1, y1;  // [x0, x1) x [y0, y1)
    int width() const { return x1 - x0; }
    int height() const { return y1 - y0; }
    // A pixel of the block, uniform at random: its index y * image_width + x.
    uint32_t uniform_pixel(int image_width, Rng& rng) const;
};

// Exactly `count` blocks covering every pixel once: B = round(sqrt(count H / W)) bands (kept within
// [1, min(count, H)], and raised until no block is narrower than a pixel) of equal height to a
// pixel, band b cut into count / B blocks, one more for the first count mod B bands, of equal
// width to a pixel. A UsageError naming `flag` unless 1 <= count <= W H (check_block_count).
std::vector<PixelBlock> make_block_grid(int width, int height, int count, const std::string& flag);
// Refuses `count` blocks of a W x H image, naming `flag`, unless 1 <= count <= W H: what
// make_block_grid needs, checked before any work.
void check_block_count(int width, int height, int count, const std::string& flag);

// A sparse reference's pixels: one uniform pixel in each block of make_block_grid(width, height,
// count), keyed by (seed, block), in the blocks' order.
std::vector<uint32_t> stratified_pixels(int width, int height, int count, uint64_t seed, const std::string& flag);

}  // namespace mrcs
