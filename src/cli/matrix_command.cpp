#include "commands.h"

#include "mrcs/matrix.h"
#include "mrcs/npy.h"
#include "mrcs/output_paths.h"
#include "mrcs/threading.h"

#include <cstdio>
#include <memory>

namespace mrcs::cli {

Action add_matrix_command(CLI::App& app) {
    auto args = std::make_shared<RenderArgs>();
    auto out = std::make_shared<std::string>();
    add_matrix_flags(app, *args);
    app.add_option("--out", *out, "the .npy file to write: A[pixel, vpl, channel], pixel = y * width + x")
        ->type_name("A.npy")->required();
    return [args, out] {
        check_output_path("--out", *out, OutputKind::Npy);
        ThreadScope threads(args->threads);
        RenderCache cache;
        const PreparedMatrix m = prepare_matrix(*args, cache);
        uint64_t rays = 0;
        write_npy(*out, {m.pixels, m.vpls, 3}, [&](const auto& sink) { rays = compute_matrix(m, sink); });
        std::printf("wrote %s: A as %zu pixels x %zu VPLs x RGB (float32, %.1f MB), %.4g shadow rays\n", out->c_str(),
                    m.pixels, m.vpls, static_cast<double>(m.pixels) * m.vpls * 3 * sizeof(float) * 1e-6,
                    static_cast<double>(rays));
        return 0;
    };
}

}  // namespace mrcs::cli
