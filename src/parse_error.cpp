#include "mrcs/parse_error.h"

#include "mrcs/error_text.h"

namespace mrcs {

std::vector<std::string> flag_names(const CLI::App& command) {
    std::vector<std::string> names;
    for (const CLI::Option* option : command.get_options()) {
        for (const std::string& n : option->get_lnames()) names.push_back("--" + n);
        for (const std::string& n : option->get_snames()) names.push_back("-" + n);
    }
    return names;
}

std::string parse_error_text(const CLI::App& app, const std::string& command, const CLI::ParseError& e) {
    const CLI::App* parsed = &app;
    std::string name = command;
    for (const CLI::App* sub : app.get_subcommands()) parsed = sub, name += " " + sub->get_name();
    const std::string what = e.what();
    if (dynamic_cast<const CLI::RequiredError*>(&e)) return what + " (" + name + " --help)";
    // "--width: 1 required INT in [1, 65536] missing": the flag ended the command line.
    const std::string missing = " missing";
    if (dynamic_cast<const CLI::ArgumentMismatch*>(&e) && what.size() > missing.size() &&
        what.compare(what.size() - missing.size(), missing.size(), missing) == 0)
        return what.substr(0, what.find(':')) + " needs a value (" + name + " --help)";
    if (!dynamic_cast<const CLI::ExtrasError*>(&e)) return what;
    for (const std::string& extra : parsed->remaining()) {
        if (extra.size() < 2 || extra[0] != '-') return "unexpected argument '" + extra + "' for " + name;
        const std::string flag = extra.substr(0, extra.find('='));
        return "unknown flag " + flag + " for " + name + did_you_mean(flag, flag_names(*parsed));
    }
    return what;
}

}  // namespace mrcs
