#include "mrcs/methods/path_method.h"

#include "mrcs/common.h"
#include "mrcs/path_tracer.h"
#include "mrcs/pixel_blocks.h"

#include <limits>
#include <optional>

namespace mrcs {

namespace {

const MethodFlag& max_bounces_flag() {
    static const MethodFlag flag{"max-bounces", "diffuse bounces after the first hit (1 = the transport of --levels 1)",
                                 "1", whole_range(0, 64)};
    return flag;
}

// A sparse reference (docs/DESIGN.md section 15).
const MethodFlag& pixels_flag() {
    static const MethodFlag flag{"pixels",
                                 "trace only N pixels, one uniform pixel in each of N near-square cells of the image "
                                 "(a sparse reference: the EXR's `sampled` layer is 1 there, RGB 0 elsewhere); "
                                 "default: every pixel",
                                 "", whole_range(1, std::numeric_limits<int32_t>::max())};
    return flag;
}

const MethodFlag& pixel_seed_flag() {
    static const MethodFlag flag{"pixel-seed", "--pixels: seed of the pixel in each cell (default: --seed)", "",
                                 whole_range(0, std::numeric_limits<int64_t>::max())};
    return flag;
}

class PathMethod final : public Method {
public:
    explicit PathMethod(const RenderSettings& s)
        : Method(path_method()), max_bounces_(static_cast<int>(s.method_flags.whole(max_bounces_flag()))) {
        const MethodFlagValues& f = s.method_flags;
        if (f.given(pixels_flag())) {
            pixels_ = static_cast<int>(f.whole(pixels_flag()));
            pixel_seed_ = f.given(pixel_seed_flag()) ? static_cast<uint64_t>(f.whole(pixel_seed_flag())) : s.seed;
        } else if (f.given(pixel_seed_flag())) {
            throw Error("--pixel-seed needs --pixels");
        }
        // A sparse reference is converged at --spp in each of its pixels; edges are for the renders
        // measured against it.
        if (pixels_ && s.edge_spp > 0) throw Error("--edge-spp does not go with --pixels (a sparse reference)");
    }

    nlohmann::json parameters() const override {
        nlohmann::json p = {{"max-bounces", max_bounces_}};
        if (pixels_) p.update({{"pixels", *pixels_}, {"pixel-seed", pixel_seed_}});
        return p;
    }

    void add_memory(const RunSize& size, MemoryEstimate& memory) const override {
        // Its radiance and emission, and the list of pixels traced.
        memory.add("path tracer", size.pixels * (sizeof(dvec3) + sizeof(Color) + sizeof(uint32_t)), kImageFlags);
        // The sampled layer: its mask, its floats and its EXR channels.
        if (pixels_) memory.add("sampled layer", size.pixels * (sizeof(Color) + 6 * sizeof(float)), kImageFlags);
    }

    void check_run(int width, int height, const RenderOutputs&, const std::string&) const override {
        if (pixels_) check_block_count(width, height, *pixels_, "--pixels");
    }

    MethodResult render(const PreparedInput& in, const RenderOutputs&) const override {
        MethodResult result;
        PathTracerOptions options{in.settings.spp, max_bounces_, in.settings.seed, in.sky.get()};
        options.edge_spp = in.settings.edge_spp;
        if (pixels_) {
            result.sampled = stratified_pixels(in.width(), in.height(), *pixels_, pixel_seed_, "--pixels");
            options.pixels = &result.sampled;
            result.report["pixels_sampled"] = result.sampled.size();
        }
        Stopwatch render;
        PathTracerResult r = render_path_traced(*in.scene->tracer, in.camera, options, true, in.ranks);
        result.timings.columns = render.seconds();
        result.rays.columns = r.rays;
        if (pixels_) {  // the whole image, black where not traced
            const size_t size = static_cast<size_t>(in.width()) * in.height();
            std::vector<dvec3> radiance(size, dvec3(0.0));
            result.emission.assign(size, Color(0.0f));
            for (size_t i = 0; i < result.sampled.size(); ++i) {
                radiance[result.sampled[i]] = r.radiance[i];
                result.emission[result.sampled[i]] = r.emission[i];
            }
            r.radiance = std::move(radiance);
        } else {
            result.emission = std::move(r.emission);
        }
        if (in.ranks.root()) result.image = to_image(in.width(), in.height(), r.radiance);
        result.report.update(to_json(r.sampling, pixels_ ? result.sampled.size() : r.radiance.size()));
        return result;
    }

private:
    int max_bounces_;
    std::optional<int> pixels_;  // a sparse reference's pixel count; none: every pixel
    uint64_t pixel_seed_ = 0;
};

}  // namespace

const MethodEntry& path_method() {
    static const MethodEntry entry{
        "path", "unbiased diffuse path tracer (--spp paths per pixel, --edge-spp at edges)", MethodInput::Camera,
        {max_bounces_flag(), pixels_flag(), pixel_seed_flag()},
        [](const RenderSettings& s, const RenderOutputs&) -> std::unique_ptr<Method> {
            return std::make_unique<PathMethod>(s);
        }};
    return entry;
}

}  // namespace mrcs
