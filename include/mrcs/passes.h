// Progressive passes (docs/DESIGN.md section 17): --passes K independent VPL sets rendered one
// after the other and averaged, --time-budget, --resume from an EXR, ranks dealt whole passes.
//
// Pass p (from 0) is exactly the single render of pass_settings(settings, p): --seed S+p, each seed
// flag of the method that was given (--mrcs-seed, --lightcuts-seed) M+p, and the clamp of
// --clamp-decay. The K-pass image is the mean of those K images as PassSums defines it, which a
// test can compute from the K single renders to the bit.
#pragma once

#include "mrcs/image.h"
#include "mrcs/image_io.h"
#include "mrcs/pipeline.h"
#include "mrcs/render_settings.h"

#include <nlohmann/json.hpp>

#include <functional>
#include <vector>

namespace mrcs {

struct MethodEntry;
class Method;

// The settings of pass p of a progressive render: a single render (passes 1, no budget, no resume).
RenderSettings pass_settings(const RenderSettings& settings, const MethodEntry& method, int pass);

// The running sums of a progressive render, per pixel and channel: of its pass images (emission
// included), their squares and their emission layers. Each is a double rounded after every pass to
// the nearest pair of floats hi + lo (hi = float(s), lo = float(s - hi)): about 48 bits, and
// stored exactly by two float EXR layers, so a resumed render goes on from the very numbers an
// uninterrupted one holds. Adding pass x: s <- hi + lo + x in double, then rounded to the pair.
// The image is float((hi + lo) / K); arithmetic runs with denormals flushed, on any thread.
class PassSums {
public:
    PassSums(int width, int height);
    void add(const Image& image, const std::vector<Color>& emission);
    int count() const { return count_; }
    int width() const { return width_; }
    int height() const { return height_; }
    Image mean() const;
    std::vector<Color> mean_emission() const;
    // The estimated relative standard error of the mean image, from the passes' spread: with
    // s2 = (Q - S^2/K) / (K - 1) each pixel's and channel's sample variance over the K passes (S, Q
    // the sums of the values and their squares) and m = S/K the mean, sqrt(sum s2/K / sum m^2) over
    // the pixels whose mean emission layer is black (those docs/DESIGN.md section 5 measures):
    // the relative RMSE of the mean against its own expectation. NaN with fewer than two passes.
    double relative_standard_error() const;
    // The EXR layers that store the sums: pass_sum, pass_sum_low, pass_squares, pass_squares_low,
    // pass_emission, pass_emission_low.
    std::vector<ImageLayer> layers() const;
    // The sums of a file's K passes: from its pass layers, or for K = 1 from its RGB and emission
    // layers (hi = the value, lo = 0: exact). An Error naming the file where a layer is missing.
    static PassSums from_file(const ImageLayers& file, int passes, const std::string& path);

private:
    struct Sum {
        std::vector<float> hi, lo;
        void add(size_t i, double x);
        double value(size_t i) const { return static_cast<double>(hi[i]) + static_cast<double>(lo[i]); }
    };
    int width_, height_, count_ = 0;
    Sum image_, squares_, emission_;
};

// Renders one pass (pipeline.cpp's single render).
using PassRender = std::function<RenderResult(const RenderSettings&, const RenderOutputs&, RenderCache&, const Ranks&)>;

// A progressive render (RenderSettings::progressive()): passes until --passes or --time-budget,
// after those of --resume's file; ranks render whole passes (pass p on rank p mod P, each alone),
// the root sums them in pass order, so the image is the same for any number of ranks and threads.
// The result holds the mean image, its emission layer and the sums' layers, the report's `passes`
// block and the EXR header's `passes` attribute that --resume reads back.
RenderResult render_passes(const RenderSettings& settings, const RenderOutputs& outputs, RenderCache& cache,
                           const Ranks& ranks, const PassRender& render_pass);

// The passes an EXR holds that a render of `settings` could continue with --resume (the same method
// and parameters but for --passes and --time-budget); 0 where it holds none or was made otherwise.
int resumable_passes(const RenderSettings& settings, const std::string& path);

// The passes-block entry of a single render of a VPL method (its one pass), from its report: what
// RenderOutputs::on_pass is given for it.
nlohmann::json single_pass_entry(const Method& method, const nlohmann::json& report);

}  // namespace mrcs
