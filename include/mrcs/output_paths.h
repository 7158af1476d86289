// Where a run's files go, checked before any work starts (docs/DESIGN.md section 6): a render that
// cannot write its outputs is refused at once, not after its minutes of work.
#pragma once

#include "mrcs/render_settings.h"

#include <string>

namespace mrcs {

// What an output file holds, and so the extension its path must have.
enum class OutputKind {
    Exr,           // .exr
    Png,           // .png
    Json,          // .json
    JsonOrStdout,  // .json, or "-": standard output
    Npy            // .npy
};

// Refuses an output that could not be written, naming `flag` and `path`: a path without `kind`'s
// extension is a UsageError (unless it is an existing device or FIFO, such as /dev/null, which is
// written directly); so is a folder. The path's folder must exist and be writable (an Error), or be
// `made_folder`, which the caller makes before it writes (a study's output folder: its nearest
// existing parent must then be a writable folder).
void check_output_path(const std::string& flag, const std::string& path, OutputKind kind,
                       const std::string& made_folder = {});

// The PNG preview and the report of a render: as given, else the EXR's name with .png and .json
// (for a device such as /dev/null, the device itself).
std::string preview_path(const RenderOutputs& outputs);
std::string report_path(const RenderOutputs& outputs);

// Every output of a render that the pipeline writes: -o (.exr), --png and --overlay (.png),
// --report (.json or -); made_folder as for check_output_path. The methods check their own
// (Method::check_run).
void check_render_outputs(const RenderOutputs& outputs, const std::string& made_folder = {});

// Whether `path` is an existing file that is neither regular nor a folder (/dev/null, a FIFO):
// written directly, since no temporary file can be renamed over it.
bool is_special_file(const std::string& path);

}  // namespace mrcs
