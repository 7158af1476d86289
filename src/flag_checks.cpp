#include "mrcs/flag_checks.h"

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>

namespace mrcs {

// CLI11's own conversions, so that a checked value is the value CLI11 stores in a bound flag.

FlagCheck finite_range(double lo, double hi) {
    const std::string range = "[" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) + "]";
    return {[lo, hi, range](std::string& value) -> std::string {
                double v = 0.0;
                if (!CLI::detail::lexical_cast(value, v) || !std::isfinite(v) || v < lo || v > hi)
                    return "'" + value + "' is not a finite number in " + range;
                char text[32];
                std::snprintf(text, sizeof text, "%.17g", v);
                value = text;
                return {};
            },
            "FLOAT in " + range};
}

FlagCheck whole_range(int64_t lo, int64_t hi) {
    const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    return {[lo, hi, range](std::string& value) -> std::string {
                int64_t v = 0;
                if (!CLI::detail::lexical_cast(value, v) || v < lo || v > hi)
                    return "'" + value + "' is not a whole number in " + range;
                value = std::to_string(v);
                return {};
            },
            "INT in " + range};
}

FlagCheck one_of(const std::vector<std::string>& names) {
    std::string list;
    for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
    return {[names, list](std::string& value) -> std::string {
                for (const std::string& n : names)
                    if (value == n) return {};
                return "'" + value + "' is not one of " + list;
            },
            "one of " + list};
}

}  // namespace mrcs
