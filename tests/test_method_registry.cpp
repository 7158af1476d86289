// The method registry (docs/DESIGN.md section 12): names, shared flags, and what it refuses.
#include "mrcs/method.h"

#include "mrcs/common.h"

#include <gtest/gtest.h>

#include <map>

namespace mrcs {
namespace {

std::string refusal(const RenderSettings& s, const RenderOutputs& o = {}) {
    try {
        make_method(s, o);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

TEST(MethodRegistry, NamesAreUniqueAndAFlagSharedByMethodsIsOneDefinition) {
    std::map<std::string, const MethodFlag*> flags;
    std::map<std::string, int> names;
    for (const MethodEntry* m : methods()) {
        EXPECT_EQ(++names[m->name], 1) << m->name;
        EXPECT_EQ(&find_method(m->name), m);
        for (const MethodFlag& f : m->flags) {
            const auto [it, first] = flags.emplace(f.name, &f);
            if (!first) {
                EXPECT_EQ(it->second->help, f.help) << f.name;
                EXPECT_EQ(it->second->default_text, f.default_text) << f.name;
            }
        }
    }
    // Messages name the methods from the registry: every one that fits, and no other.
    const std::string vpl_methods = method_names(MethodInput::Vpls);
    const std::string unknown = refusal([] { RenderSettings s; s.method = "fast"; return s; }());
    EXPECT_NE(unknown.find("'fast' is not "), std::string::npos) << unknown;
    for (const MethodEntry* m : methods()) {
        EXPECT_EQ(vpl_methods.find(m->name) != std::string::npos, m->input == MethodInput::Vpls) << m->name;
        EXPECT_NE(unknown.find(m->name), std::string::npos) << m->name;
    }
    EXPECT_EQ(vpl_methods.substr(0, 13), "full, mrcs, r") << "in the registry's order, joined by commas and 'or'";
}

TEST(MethodRegistry, EachMethodReportsItsOwnParametersResolved) {
    RenderSettings s;
    s.seed = 7;
    s.method = "mrcs";
    s.method_flags.set("columns", "90");
    s.method_flags.set("block-samples", "all");
    const nlohmann::json mrcs = make_method(s, {})->parameters();
    EXPECT_EQ(mrcs["phase1"], 60);  // round(2c/3)
    EXPECT_EQ(mrcs["mrcs-seed"], 7);  // --seed
    EXPECT_EQ(mrcs["block-samples"], "all");
    s.method = "random";
    EXPECT_EQ(make_method(s, {})->parameters(), (nlohmann::json{{"columns", 90}, {"mrcs-seed", 7}}));
    s.method = "full";
    EXPECT_TRUE(make_method(s, {})->parameters().empty());
    // A flag read by its method is checked there too, whatever gave it.
    s.method = "mrcs";
    s.method_flags.set("rows", "0");
    EXPECT_NE(refusal(s).find("--rows: '0' is not a whole number in [1, 1048576]"), std::string::npos) << refusal(s);
}

TEST(MethodRegistry, AFlagOfOneMethodIsRefusedByAnotherOnlyWhereItSaysSo) {
    RenderSettings s;
    s.method = "full";
    s.method_flags.set("rows", "20");  // ignored by full
    s.method_flags.set("seeds", "1");  // the default
    EXPECT_EQ(refusal(s), "");
    s.method_flags.set("seeds", "3");
    EXPECT_EQ(refusal(s), "--seeds needs --method mrcs or lightslice");
    s.method = "path";
    s.method_flags = {};
    RenderOutputs aovs;
    aovs.aovs = true;
    EXPECT_EQ(refusal(s, aovs), "--aovs is not available with --method path");
}

}  // namespace
}  // namespace mrcs
