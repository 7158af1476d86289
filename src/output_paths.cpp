#include "mrcs/output_paths.h"

#include "mrcs/common.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace mrcs {

namespace fs = std::filesystem;

namespace {

struct KindText {
    const char* extension;
    const char* what;
};

KindText text_of(OutputKind kind) {
    switch (kind) {
    case OutputKind::Exr: return {".exr", "the EXR (float RGB with its emission layer and AOVs)"};
    case OutputKind::Png: return {".png", "a PNG image"};
    case OutputKind::Json:
    case OutputKind::JsonOrStdout: return {".json", "a JSON report"};
    case OutputKind::Npy: return {".npy", "a NumPy array"};
    }
    return {"", ""};
}

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return s;
}

bool writable_folder(const fs::path& folder) { return access(folder.c_str(), W_OK | X_OK) == 0; }

// A folder the caller will make: its nearest existing parent must be a writable folder.
void check_makeable(const std::string& where, const fs::path& folder) {
    fs::path parent = folder;
    while (!parent.empty() && !fs::exists(parent)) parent = parent.parent_path();
    if (parent.empty()) parent = ".";
    if (!fs::is_directory(parent))
        throw Error(where + ": cannot make the folder " + folder.string() + ": " + parent.string() + " is not a folder");
    if (!writable_folder(parent))
        throw Error(where + ": cannot make the folder " + folder.string() + ": " + parent.string() + " is not writable");
}

}  // namespace

bool is_special_file(const std::string& path) {
    struct stat s;
    return stat(path.c_str(), &s) == 0 && !S_ISREG(s.st_mode) && !S_ISDIR(s.st_mode);
}

void check_output_path(const std::string& flag, const std::string& path, OutputKind kind, const std::string& made_folder) {
    const KindText t = text_of(kind);
    if (path.empty()) throw UsageError(flag + ": the path is empty");
    if (kind == OutputKind::JsonOrStdout && path == "-") return;
    if (is_special_file(path)) return;
    const std::string where = flag + " " + path;
    if (fs::is_directory(path)) throw UsageError(where + ": is a folder; " + t.what + " needs a file name");
    if (lower(fs::path(path).extension().string()) != t.extension)
        throw UsageError(where + ": " + t.what + " must be a " + t.extension + " file" +
                         (kind == OutputKind::JsonOrStdout ? " (or - for standard output)" : ""));
    const fs::path folder = fs::path(path).has_parent_path() ? fs::path(path).parent_path() : fs::path(".");
    if (!made_folder.empty() && !fs::exists(folder) &&
        folder.lexically_normal() == fs::path(made_folder).lexically_normal())
        return check_makeable(where, folder);
    if (!fs::is_directory(folder)) throw Error(where + ": the folder " + folder.string() + " does not exist");
    if (!writable_folder(folder)) throw Error(where + ": the folder " + folder.string() + " is not writable");
}

namespace {

std::string beside_exr(const RenderOutputs& outputs, const std::string& given, const char* extension) {
    if (!given.empty()) return given;
    if (is_special_file(outputs.exr)) return outputs.exr;
    return fs::path(outputs.exr).replace_extension(extension).string();
}

}  // namespace

std::string preview_path(const RenderOutputs& outputs) { return beside_exr(outputs, outputs.png, ".png"); }

std::string report_path(const RenderOutputs& outputs) { return beside_exr(outputs, outputs.report, ".json"); }

void check_render_outputs(const RenderOutputs& outputs, const std::string& made_folder) {
    check_output_path("-o", outputs.exr, OutputKind::Exr, made_folder);
    check_output_path("--png", preview_path(outputs), OutputKind::Png, made_folder);
    check_output_path("--report", report_path(outputs), OutputKind::JsonOrStdout, made_folder);
    if (!outputs.overlay.empty()) check_output_path("--overlay", outputs.overlay, OutputKind::Png, made_folder);
}

}  // namespace mrcs
