// The argument parser's (CLI11's) errors as the one-line messages of every other error
// (docs/DESIGN.md section 6), for the command line, a study's runs and Python's keywords alike.
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace mrcs {

// The long and short names of a command's flags ("--width", "-o").
std::vector<std::string> flag_names(const CLI::App& command);

// `e`, raised by parsing `app` (named `command` in messages: "mrcs", "mrcs render"), on one line:
// an argument no flag takes names the nearest flag of the command that was parsed ("unknown flag
// --widht for mrcs render (did you mean --width?)"), a missing argument or value the command's --help.
std::string parse_error_text(const CLI::App& app, const std::string& command, const CLI::ParseError& e);

}  // namespace mrcs
