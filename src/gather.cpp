#include "mrcs/gather.h"

#include "mrcs/rng.h"

#include <tbb/parallel_for.h>

namespace mrcs {

std::vector<vec2> pixel_samples(int count, uint64_t seed, uint32_t pixel, bool jitter) {
    if (count == 1 && !jitter) return {vec2(0.5f)};
    Rng rng(hash_key(seed, 0x9a7e5, pixel));
    const int side = static_cast<int>(std::sqrt(static_cast<double>(count)));
    std::vector<vec2> out(count);
    for (int s = 0; s < count; ++s) {
        if (s < side * side)
            out[s] = vec2((s % side + rng.uniform()) / side, (s / side + rng.uniform()) / side);
        else
            out[s] = vec2(rng.uniform(), rng.uniform());
    }
    return out;
}

bool reflects(const SurfaceHit& hit) {
    if (hit.brdf.is_lambertian()) return !is_black(hit.albedo);
    return hit.brdf.metallic < 1.0f || !is_black(hit.brdf.base_color);
}

GatherPoints make_gather_points(const RayTracer& tracer, const ImageCamera& camera, int spp, uint64_t seed,
                                const Environment* sky, int edge_spp, bool jitter) {
    const Scene& scene = tracer.scene();
    GatherPoints g;
    g.width = camera.width();
    g.height = camera.height();
    g.sampling = make_pixel_sampling(tracer, camera, spp, edge_spp);
    const size_t pixels = static_cast<size_t>(g.width) * g.height;
    g.emission.assign(pixels, Color(0.0f));
    g.albedo.assign(pixels, Color(0.0f));
    g.normal.assign(pixels, vec3(0.0f));
    g.depth.assign(pixels, 0.0f);

    const int tiles_x = (g.width + GatherPoints::kTile - 1) / GatherPoints::kTile;
    const int tiles_y = (g.height + GatherPoints::kTile - 1) / GatherPoints::kTile;
    struct Sample { SurfaceHit hit; uint32_t pixel; int samples; vec3 outgoing; };
    std::vector<std::vector<Sample>> per_tile(static_cast<size_t>(tiles_x) * tiles_y);

    tbb::parallel_for(size_t(0), per_tile.size(), [&](size_t t) {
        const int x0 = static_cast<int>(t % tiles_x) * GatherPoints::kTile;
        const int y0 = static_cast<int>(t / tiles_x) * GatherPoints::kTile;
        // 4 x 4 pixel quads in row order, pixels in row order inside each quad.
        for (int qy = 0; qy < GatherPoints::kTile; qy += 4)
            for (int qx = 0; qx < GatherPoints::kTile; qx += 4)
                for (int dy = 0; dy < 4; ++dy)
                    for (int dx = 0; dx < 4; ++dx) {
                        const int x = x0 + qx + dx, y = y0 + qy + dy;
                        if (x >= g.width || y >= g.height) continue;
                        const uint32_t pixel = static_cast<uint32_t>(y) * g.width + x;
                        const int samples = g.sampling.samples(pixel);
                        const float n = static_cast<float>(samples);
                        for (const vec2& s : pixel_samples(samples, seed, pixel, jitter)) {
                            const vec3 dir = camera.direction(x + s.x, y + s.y);
                            const Hit hit = tracer.intersect(camera.origin(x + s.x, y + s.y), dir);
                            if (!hit.valid) {
                                if (sky) g.emission[pixel] += sky->radiance(dir) / n;
                                continue;
                            }
                            const SurfaceHit sh = scene.surface_at(hit.triangle, hit.u, hit.v, dir);
                            g.emission[pixel] += sh.emission / n;
                            g.albedo[pixel] += sh.albedo / n;
                            g.normal[pixel] += sh.shading_normal / n;
                            g.depth[pixel] += hit.t / n;
                            if (reflects(sh)) per_tile[t].push_back({sh, pixel, samples, -dir});
                        }
                    }
    });

    g.pixel_first.assign(pixels, 0);
    g.pixel_count.assign(pixels, 0);
    g.tile_begin.push_back(0);
    for (const auto& tile : per_tile) {
        for (const Sample& s : tile) {
            if (g.pixel_count[s.pixel]++ == 0) g.pixel_first[s.pixel] = static_cast<uint32_t>(g.pixel.size());
            g.position.push_back(s.hit.position);
            g.shading_normal.push_back(s.hit.shading_normal);
            g.geometric_normal.push_back(s.hit.geometric_normal);
            g.weight.push_back(s.hit.brdf.is_lambertian() ? s.hit.albedo * (kInvPi / static_cast<float>(s.samples))
                                                          : Color(1.0f / static_cast<float>(s.samples)));
            g.brdf.push_back(s.hit.brdf);
            g.outgoing.push_back(s.outgoing);
            g.pixel.push_back(s.pixel);
        }
        g.tile_begin.push_back(static_cast<uint32_t>(g.pixel.size()));
    }
    return g;
}

GatherPoints select_tiles(const GatherPoints& g, const std::vector<size_t>& tiles) {
    GatherPoints out;
    out.width = g.width;
    out.height = g.height;
    out.sampling = g.sampling;
    out.tile_begin.push_back(0);
    for (size_t t : tiles) {
        for (uint32_t i = g.tile_begin[t]; i < g.tile_begin[t + 1]; ++i) {
            out.position.push_back(g.position[i]);
            out.shading_normal.push_back(g.shading_normal[i]);
            out.geometric_normal.push_back(g.geometric_normal[i]);
            out.weight.push_back(g.weight[i]);
            out.brdf.push_back(g.brdf[i]);
            out.outgoing.push_back(g.outgoing[i]);
            out.pixel.push_back(g.pixel[i]);
        }
        out.tile_begin.push_back(static_cast<uint32_t>(out.pixel.size()));
    }
    return out;
}

}  // namespace mrcs
