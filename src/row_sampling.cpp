#include "mrcs/row_sampling.h"

#include "mrcs/progress.h"
#include "mrcs/rng.h"

#include <tbb/parallel_for.h>

#include <algorithm>

namespace mrcs {

namespace {

// The factor pair sx * sy = k whose shape is closest to the block's.
std::pair<int, int> strata_shape(int k, const PixelBlock& b) {
    const double aspect = static_cast<double>(b.width()) / b.height();
    std::pair<int, int> best{k, 1};
    double best_error = 1e300;
    for (int sx = 1; sx <= k; ++sx)
        if (k % sx == 0) {
            const double e = std::abs(std::log(static_cast<double>(sx) / (k / sx) / aspect));
            if (e < best_error) best_error = e, best = {sx, k / sx};
        }
    return best;
}

}  // namespace

std::vector<std::vector<uint32_t>> choose_row_pixels(const std::vector<PixelBlock>& blocks, int width,
                                                     const RowOptions& options) {
    std::vector<std::vector<uint32_t>> out(blocks.size());
    for (size_t i = 0; i < blocks.size(); ++i) {
        const PixelBlock& b = blocks[i];
        Rng rng(hash_key(options.seed, 0x70775, i));
        auto pixel = [&](int x, int y) { return static_cast<uint32_t>(y) * width + x; };
        const int area = b.width() * b.height();
        if (options.estimator == RowEstimator::Point) {
            out[i].push_back(b.uniform_pixel(width, rng));
        } else if (options.block_samples == 0 || options.block_samples >= area) {
            for (int y = b.y0; y < b.y1; ++y)
                for (int x = b.x0; x < b.x1; ++x) out[i].push_back(pixel(x, y));
        } else {
            const auto [sx, sy] = strata_shape(options.block_samples, b);
            for (int v = 0; v < sy; ++v)
                for (int u = 0; u < sx; ++u) {
                    // Stratum [u/sx, (u+1)/sx) x [v/sy, (v+1)/sy) of the block, at least one pixel.
                    const int xa = b.x0 + u * b.width() / sx, xb = std::max(xa + 1, b.x0 + (u + 1) * b.width() / sx);
                    const int ya = b.y0 + v * b.height() / sy, yb = std::max(ya + 1, b.y0 + (v + 1) * b.height() / sy);
                    out[i].push_back(pixel(std::min(b.x1 - 1, xa + static_cast<int>(rng.below(xb - xa))),
                                           std::min(b.y1 - 1, ya + static_cast<int>(rng.below(yb - ya)))));
                }
        }
    }
    return out;
}

uint64_t sample_row(const RayTracer& tracer, const GatherPoints& g, RowSample sample, const std::vector<Vpl>& vpls,
                    float clamp2, float* out) {
    constexpr size_t kStream = 256;
    ShadowRay rays[kStream];
    uint32_t which[kStream];
    Color value[kStream];
    uint64_t traced = 0;
    std::fill(out, out + 3 * vpls.size(), 0.0f);
    const uint32_t first = sample.first, last = first + sample.count;
    for (size_t j0 = 0; j0 < vpls.size(); j0 += kStream) {
        const size_t j1 = std::min(vpls.size(), j0 + kStream);
        for (uint32_t i = first; i < last; ++i) {
            size_t count = 0;
            for (size_t j = j0; j < j1; ++j) {
                const Color c = unshadowed_contribution(vpls[j], g, i, clamp2);
                if (is_black(c)) continue;
                const RayTracer::Segment seg = shadow_segment(tracer, g.position[i], g.geometric_normal[i], vpls[j]);
                rays[count] = make_shadow_ray(seg.origin, seg.direction, seg.tfar);
                which[count] = static_cast<uint32_t>(j);
                value[count++] = c;
            }
            tracer.occluded_stream(rays, count);
            traced += count;
            for (size_t k = 0; k < count; ++k)
                if (!rays[k].occluded())
                    for (int c = 0; c < 3; ++c) out[3 * which[k] + c] += value[k][c];
        }
    }
    return traced;
}

uint64_t pixel_row(const RayTracer& tracer, const GatherPoints& g, uint32_t pixel, const std::vector<Vpl>& vpls,
                   float clamp2, float* out) {
    return sample_row(tracer, g, {g.pixel_first[pixel], g.pixel_count[pixel]}, vpls, clamp2, out);
}

ReducedMatrix reduce_rows(const RayTracer& tracer, const GatherPoints& g, const std::vector<Vpl>& vpls,
                          const std::vector<std::vector<RowSample>>& groups, float clamp_distance, bool show_progress,
                          const Ranks& ranks) {
    ReducedMatrix m;
    const size_t n = vpls.size();
    m.R.setZero(3 * static_cast<Eigen::Index>(groups.size()), static_cast<Eigen::Index>(n));
    const float clamp2 = clamp_distance * clamp_distance;

    // Groups in parallel; the samples of a group are summed in a fixed order.
    const std::vector<size_t> mine = ranks.owned(groups.size());
    std::vector<uint64_t> rays(mine.size(), 0);
    Progress progress("rows", show_progress ? mine.size() : 0);
    tbb::parallel_for(size_t(0), mine.size(), [&](size_t k) {
        const size_t b = mine[k];
        std::vector<float> row(3 * n), sum(3 * n, 0.0f);
        for (const RowSample& sample : groups[b]) {
            rays[k] += sample_row(tracer, g, sample, vpls, clamp2, row.data());
            for (size_t i = 0; i < sum.size(); ++i) sum[i] += row[i];
        }
        const float inv = 1.0f / static_cast<float>(groups[b].size());
        for (size_t j = 0; j < n; ++j)
            for (int c = 0; c < 3; ++c) m.R(3 * static_cast<Eigen::Index>(b) + c, static_cast<Eigen::Index>(j)) = sum[3 * j + c] * inv;
        if (show_progress) progress.advance();
    });
    for (uint64_t r : rays) m.shadow_rays += r;
    m.shadow_rays = ranks.sum(m.shadow_rays);
    // A group's row is three rows of R, strided in its column-major storage.
    const auto row_bytes = [&](size_t) { return 3 * n * sizeof(float); };
    ranks.gather_items(
        groups.size(), row_bytes,
        [&](size_t b, char* out) {
            float* v = reinterpret_cast<float*>(out);
            for (size_t j = 0; j < n; ++j)
                for (int c = 0; c < 3; ++c) v[3 * j + c] = m.R(3 * static_cast<Eigen::Index>(b) + c, static_cast<Eigen::Index>(j));
        },
        [&](size_t b, const char* in) {
            const float* v = reinterpret_cast<const float*>(in);
            for (size_t j = 0; j < n; ++j)
                for (int c = 0; c < 3; ++c) m.R(3 * static_cast<Eigen::Index>(b) + c, static_cast<Eigen::Index>(j)) = v[3 * j + c];
        });
    return m;
}

ReducedMatrix sample_rows(const RayTracer& tracer, const GatherPoints& g, const std::vector<Vpl>& vpls,
                          const RowOptions& options, bool show_progress, const Ranks& ranks) {
    const std::vector<std::vector<uint32_t>> pixels =
        choose_row_pixels(make_block_grid(g.width, g.height, options.rows, "--rows"), g.width, options);
    std::vector<std::vector<RowSample>> groups(pixels.size());
    for (size_t b = 0; b < pixels.size(); ++b)
        for (uint32_t p : pixels[b]) groups[b].push_back({g.pixel_first[p], g.pixel_count[p]});
    ReducedMatrix m = reduce_rows(tracer, g, vpls, groups, options.clamp_distance, show_progress, ranks);
    m.pixels = pixels;
    return m;
}

}  // namespace mrcs
