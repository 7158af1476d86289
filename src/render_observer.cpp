#include "mrcs/render_observer.h"

#include <algorithm>

namespace mrcs {

namespace {
thread_local RenderObserver* this_thread_observer = nullptr;  // the ObserverScope's
}  // namespace

ObserverScope::ObserverScope(RenderObserver* observer) : previous_(this_thread_observer) {
    this_thread_observer = observer;
}
ObserverScope::~ObserverScope() { this_thread_observer = previous_; }

RenderObserver* current_observer() { return this_thread_observer; }

void report_gather_tile(RenderObserver& observer, const GatherPoints& g, size_t tile,
                        const std::vector<dvec3>& point_values) {
    constexpr int kTile = GatherPoints::kTile;
    const int tiles_x = (g.width + kTile - 1) / kTile, tiles_y = (g.height + kTile - 1) / kTile;
    if (g.tiles() != static_cast<size_t>(tiles_x) * tiles_y)
        throw Error("internal: report_gather_tile needs the whole image's tiles");
    const int x0 = static_cast<int>(tile % tiles_x) * kTile, y0 = static_cast<int>(tile / tiles_x) * kTile;
    const PixelBlock block{x0, y0, std::min(x0 + kTile, g.width), std::min(y0 + kTile, g.height)};
    std::vector<Color> rgb;
    rgb.reserve(static_cast<size_t>(block.width()) * block.height());
    for (int y = block.y0; y < block.y1; ++y)
        for (int x = block.x0; x < block.x1; ++x) {
            const uint32_t p = static_cast<uint32_t>(y) * g.width + x;
            dvec3 v(0.0);  // sum_per_pixel's sum: the pixel's points, in gather order
            for (uint32_t i = g.pixel_first[p]; i < g.pixel_first[p] + g.pixel_count[p]; ++i) v += point_values[i];
            v += dvec3(g.emission[p]);
            rgb.push_back(Color(v));
        }
    observer.block_done(block, rgb);
}

}  // namespace mrcs
