// The checks of a render's flags: every numeric flag refuses NaN, infinities and values out of
// range by name (docs/DESIGN.md section 1). One definition for the flags bound by the command line and
// for the methods' own flags, which read their values through the same checks (method.h).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace mrcs {

struct FlagCheck {
    // Returns what is wrong with `value` (empty if nothing) and rewrites it in its canonical form
    // ("010" as "8", as the command line reads it), so that a value is read the same everywhere.
    std::function<std::string(std::string& value)> check;
    std::string description;  // what is allowed, for --help: "INT in [1, 65536]"
};

// A float: finite (no NaN, no infinity) and within [lo, hi].
FlagCheck finite_range(double lo, double hi);
// A whole number within [lo, hi] (no fraction, no NaN, no wrap-around).
FlagCheck whole_range(int64_t lo, int64_t hi);
// One of the names.
FlagCheck one_of(const std::vector<std::string>& names);

}  // namespace mrcs
