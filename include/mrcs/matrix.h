// The full matrix A (docs/DESIGN.md section 3) of a scene's VPL set: pixels x VPLs x RGB, pixel =
// y * width + x, computed a chunk of pixels at a time for `mrcs matrix` (to .npy) and Python.
#pragma once

#include "mrcs/prepare.h"
#include "mrcs/render_settings.h"

#include <CLI/CLI.hpp>

#include <cstdint>
#include <functional>

namespace mrcs {

// The scene, VPL, sky and resource flags, and --max-matrix-bytes (settings.h).
void add_matrix_flags(CLI::App& app, RenderArgs& args);

// The input of A, guarded (the VPLs, gather points and rows in flight) and refused over
// --max-matrix-bytes.
struct PreparedMatrix {
    PreparedInput input;
    size_t pixels = 0, vpls = 0;
};
PreparedMatrix prepare_matrix(const RenderArgs& args, RenderCache& cache);

// Computes A in pixel order, calling sink(values, count) with each chunk of count floats; returns
// the shadow rays traced.
uint64_t compute_matrix(const PreparedMatrix& matrix, const std::function<void(const float*, size_t)>& sink);

}  // namespace mrcs
