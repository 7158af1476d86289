#include "mrcs/method_flags.h"

#include "mrcs/common.h"

namespace mrcs {

std::string MethodFlagValues::text(const MethodFlag& flag) const {
    const auto it = given_.find(flag.name);
    std::string value = it != given_.end() ? it->second : flag.default_text;
    if (it == given_.end() && value.empty()) throw Error("internal: --" + flag.name + " has no default");
    const std::string wrong = flag.check.check(value);
    if (!wrong.empty()) throw Error("--" + flag.name + ": " + wrong);
    return value;
}

int64_t MethodFlagValues::whole(const MethodFlag& flag) const { return std::stoll(text(flag)); }

double MethodFlagValues::number(const MethodFlag& flag) const { return std::stod(text(flag)); }

}  // namespace mrcs
