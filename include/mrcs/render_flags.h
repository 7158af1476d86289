// The flags of the commands that render a scene, bound from the one description of the settings
// (settings.h) and the methods' own flags (method.h), so `render`, `batch` (whose study keys are
// these flags), `matrix`, `bench` and Python share one definition, its checks and its --help.
#pragma once

#include "mrcs/flag_checks.h"
#include "mrcs/render_settings.h"
#include "mrcs/settings.h"

#include <CLI/CLI.hpp>

#include <functional>
#include <initializer_list>
#include <string>
#include <vector>

namespace mrcs {

// Gives `option` the check, which CLI11 runs on every value, and its type in words for --help
// ("INT in [1, 64]", "formfactor|seed", "R,G,B"); returns the option.
CLI::Option* with_check(CLI::Option* option, const FlagCheck& check);

// Binds `names` ("--spp", "scene", "-o,--output"): its check, its type in words ("INT in [1, 64]",
// "formfactor|seed", "R,G,B", a switch takes none) and its default ("1", "the scene's") in --help;
// every value given, checked and canonical, goes to `store` (a switch's as "true").
CLI::Option* bind_flag(CLI::App& app, const std::string& names, const std::string& help, const FlagCheck& check,
                       const std::string& default_words, std::function<void(const std::string&)> store);
// The settings of these groups, in the description's order.
void add_settings(CLI::App& app, RenderArgs& args, std::initializer_list<SettingGroup> groups);
// The flags of these methods, each once, in a group named `group_prefix` and the methods of the
// list that take it ("--method mrcs, lightslice").
void add_method_flags(CLI::App& app, RenderSettings& settings, const std::vector<std::string>& methods,
                      const std::string& group_prefix = "--method ");
// Every flag of `mrcs render`: --method, every setting but --max-matrix-bytes, and every method's flags.
void add_render_flags(CLI::App& app, RenderArgs& args);

}  // namespace mrcs
