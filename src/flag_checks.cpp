#include "mrcs/flag_checks.h"

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>

namespace mrcs {

// CLI11's own conversions, so that a checked value is the value CLI11 would store in a bound flag.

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
            "FLOAT in " + range, FlagKind::Float};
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
            "INT in " + range, FlagKind::Int};
}

FlagCheck one_of(const std::vector<std::string>& names) {
    std::string list, bar;
    for (const std::string& n : names) {
        list += (list.empty() ? "" : ", ") + n;
        bar += (bar.empty() ? "" : "|") + n;
    }
    return {[names, list](std::string& value) -> std::string {
                for (const std::string& n : names)
                    if (value == n) return {};
                return "'" + value + "' is not one of " + list;
            },
            bar, FlagKind::Enum, names};
}

FlagCheck switch_flag() {
    return {[](std::string& value) -> std::string {
                if (value == "true" || value == "1") value = "true";
                else if (value == "false" || value == "0") value = "false";
                else return "'" + value + "' is neither true nor false";
                return {};
            },
            "", FlagKind::Bool};
}

FlagCheck any_text(const std::string& description, FlagKind kind) {
    return {[](std::string&) { return std::string(); }, description, kind};
}

namespace {

// Each comma-separated item of the value through `item`, the canonical items joined again.
FlagCheck list_check(const FlagCheck& item, size_t count, const std::string& what, const std::string& description,
                     FlagKind kind) {
    return {[item, count, what](std::string& value) -> std::string {
                std::vector<std::string> parts = CLI::detail::split(value, ',');
                if (value.empty() || (count > 0 && parts.size() != count))
                    return "'" + value + "' is not " + what;
                std::string canonical;
                for (std::string& part : parts) {
                    const std::string wrong = item.check(part);
                    if (!wrong.empty()) return wrong;
                    canonical += (canonical.empty() ? "" : ",") + part;
                }
                value = canonical;
                return {};
            },
            description, kind};
}

}  // namespace

FlagCheck whole_list(int64_t lo, int64_t hi) {
    return list_check(whole_range(lo, hi), 0, "a list of whole numbers",
                      "N1[,N2..] in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", FlagKind::IntList);
}

FlagCheck rgb_range(double lo, double hi) {
    return list_check(finite_range(lo, hi), 3, "three numbers R,G,B",
                      "R,G,B in [" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) + "]", FlagKind::Rgb);
}

}  // namespace mrcs
