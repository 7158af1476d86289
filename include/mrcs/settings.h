// Every shared setting of a render described once (docs/DESIGN.md section 6): per flag its name, help
// text, check (and with it its kind and default), the methods that read it, the cache keys it
// enters and how it is read from text into RenderArgs and written back. From this one table come
// the command line's binding and --help (render_flags.h), a study's keys, the report's
// `parameters`, the VPL and gather-point cache keys (prepare.h), the refusal of a flag the method
// does not read, and the description Python builds its keyword parameters from. The methods' own
// flags (method_flags.h) go through the same binding, refusal and export.
#pragma once

#include "mrcs/flag_checks.h"
#include "mrcs/render_settings.h"

#include <nlohmann/json.hpp>

#include <functional>
#include <string>
#include <vector>

namespace mrcs {

struct MethodEntry;

// The flags a command binds, by group: `render` all but Matrix; `matrix` and `bench` Scene, Vpls,
// Sky and Run (and matrix Matrix).
enum class SettingGroup { Scene, Vpls, Sky, Shading, Run, Matrix, Outputs };

// The cache keys (prepare.h's RenderCache) a setting enters, as bits.
enum CacheKey : unsigned { kSceneKey = 1u, kSkyKey = 2u, kVplKey = 4u, kGatherKey = 8u };

struct Setting {
    std::string name;  // --NAME (the scene: the positional argument `scene`), a study's key, Python's name_x
    std::string help;
    FlagCheck check;
    SettingGroup group;
    bool vpl_methods_only;     // read only by the methods that render from VPLs (MethodInput::Vpls)
    unsigned keys;             // the CacheKey bits it enters
    bool parameter;            // written to the report's `parameters` (else the report has it elsewhere)
    bool needs_sky;            // means nothing without a sky: left out of `parameters` and the keys then
    std::string default_help;  // the default in words where it is no value (--width: the scene's); else empty
    std::function<std::string(const RenderArgs&)> get;             // the value as canonical text
    std::function<void(RenderArgs&, const std::string&)> set;      // from text its check has passed

    // The value when not given, as text; empty where it is none or default_help says it.
    std::string default_text() const;
    // The value as JSON: a number, true/false, a list, a string; null where none is set.
    nlohmann::json value(const RenderArgs& args) const;
    bool read_by(const MethodEntry& method) const;
};

// Every shared setting, in --help's order.
const std::vector<Setting>& settings();
// The setting of that name, or null.
const Setting* find_setting(const std::string& name);
// Checks `text` and sets it, recording the flag as given; an Error naming the flag otherwise.
void set_setting(RenderArgs& args, const Setting& setting, std::string text);

// The cache key of what `key` makes from these settings (kVplKey: the VPL set; kGatherKey: the
// gather points, with width and height as resolved; kSceneKey, kSkyKey): the JSON object of every
// member setting's value, files as absolute paths. Equal exactly when two runs can share it.
std::string cache_key(const RenderSettings& settings, CacheKey key);

// Whether `method` reads the flag `name` (a setting or a method's own flag); true for a name that
// is neither. "--rows is not read by --method full (it is read by mrcs or lightslice)" otherwise.
bool method_reads(const MethodEntry& method, const std::string& name);
std::string not_read_message(const MethodEntry& method, const std::string& name);

// Every flag of `mrcs render` but --method, and `mrcs matrix`'s, for Python (`_mrcs._settings()`):
// [{name, kind (int|float|bool|text|file|enum|int_list|rgb), default, help, choices, methods (the
// names of the methods that read it), commands (render, matrix)}], the shared settings first, then
// each method flag once.
nlohmann::json settings_json();

}  // namespace mrcs
