// The checks of a render's flags: every numeric flag refuses NaN, infinities and values out of
// range by name (docs/DESIGN.md section 1). One definition for the shared settings (settings.h) and
// for the methods' own flags (method_flags.h), which read their values through the same checks.
// A check also says what kind of value it takes, so --help, the study keys and Python's typed
// keywords follow from it.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace mrcs {

// What a flag's value is.
enum class FlagKind {
    Int,      // a whole number
    Float,    // a real number
    Bool,     // a switch: given is true
    Text,     // free text (a name, an output file, "K|all")
    File,     // a file read as input: a study resolves it against its folder
    Enum,     // one of `choices`
    IntList,  // N1[,N2..]
    Rgb       // R,G,B
};

struct FlagCheck {
    // Returns what is wrong with `value` (empty if nothing) and rewrites it in its canonical form
    // ("010" as "8", as the command line reads it), so that a value is read the same everywhere.
    std::function<std::string(std::string& value)> check;
    std::string description;  // what is allowed, for --help: "INT in [1, 65536]", "formfactor|seed"
    FlagKind kind = FlagKind::Text;
    std::vector<std::string> choices;  // FlagKind::Enum: the names, in the order of the enum they stand for
};

// A float: finite (no NaN, no infinity) and within [lo, hi].
FlagCheck finite_range(double lo, double hi);
// A whole number within [lo, hi] (no fraction, no NaN, no wrap-around).
FlagCheck whole_range(int64_t lo, int64_t hi);
// One of the names; an enum's value is its name's index.
FlagCheck one_of(const std::vector<std::string>& names);
// A switch ("true" or "false" as text).
FlagCheck switch_flag();
// Any text, described as `description` ("FILE.png", "K|NAME"); `kind` Text or File.
FlagCheck any_text(const std::string& description, FlagKind kind = FlagKind::Text);
// A comma-separated list of whole numbers in [lo, hi]: N1[,N2..].
FlagCheck whole_list(int64_t lo, int64_t hi);
// Three comma-separated finite numbers in [lo, hi]: R,G,B.
FlagCheck rgb_range(double lo, double hi);

}  // namespace mrcs
