// A method's own flags (method.h): declared by the method, given as text by name (the command
// line, a study's JSON keys and Python all hand over text under the flag's name), and read by the
// method, typed and checked, when it is made. A render's settings so keep no struct of every
// method's fields, and a flag two methods take (`--columns`: mrcs and random) is one MethodFlag
// that both list. A method flag given to a method that does not list it is refused (make_method).
// They are bound, shown in --help and exported to Python as the shared settings are (settings.h).
#pragma once

#include "mrcs/flag_checks.h"

#include <cstdint>
#include <map>
#include <string>

namespace mrcs {

// One flag of a method, `--NAME`: also its key in a study, its Python keyword (`_` for `-`) and its
// name in the report's parameters. Its check says its kind (flag_checks.h).
struct MethodFlag {
    std::string name;
    std::string help;
    std::string default_text;  // the value when not given (shown in --help); empty: none, the method resolves it
    FlagCheck check;
    bool pass_seed = false;  // a seed: progressive pass p adds p to it where it is given (passes.h)
};

// The method flags a render was given, as text by name.
class MethodFlagValues {
public:
    void set(const std::string& name, const std::string& text) { given_[name] = text; }
    bool given(const MethodFlag& flag) const { return given_.count(flag.name) > 0; }
    const std::map<std::string, std::string>& given() const { return given_; }
    // The value given, else the flag's default, through the flag's check: canonical, or an Error
    // naming the flag.
    std::string text(const MethodFlag& flag) const;
    int64_t whole(const MethodFlag& flag) const;
    double number(const MethodFlag& flag) const;
    // An enum flag's value: the index of its name among the check's choices, which are in E's order.
    template <class E>
    E choice(const MethodFlag& flag) const {
        const std::string name = text(flag);
        size_t i = 0;
        while (flag.check.choices.at(i) != name) ++i;
        return static_cast<E>(i);
    }

private:
    std::map<std::string, std::string> given_;
};

}  // namespace mrcs
