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
    const auto given = [](const std::string& method, const std::map<std::string, std::string>& flags) {
        RenderSettings s;
        s.seed = 7;
        s.method = method;
        for (const auto& [name, text] : flags) s.method_flags.set(name, text);
        return s;
    };
    const nlohmann::json mrcs = make_method(given("mrcs", {{"columns", "90"}, {"block-samples", "all"}}), {})->parameters();
    EXPECT_EQ(mrcs["phase1"], 60);  // round(2c/3)
    EXPECT_EQ(mrcs["mrcs-seed"], 7);  // --seed
    EXPECT_EQ(mrcs["block-samples"], "all");
    EXPECT_EQ(make_method(given("random", {{"columns", "90"}}), {})->parameters(),
              (nlohmann::json{{"columns", 90}, {"mrcs-seed", 7}}));
    EXPECT_TRUE(make_method(given("full", {}), {})->parameters().empty());
    // A flag read by its method is checked there too, whatever gave it.
    const std::string zero = refusal(given("mrcs", {{"rows", "0"}}));
    EXPECT_NE(zero.find("--rows: '0' is not a whole number in [1, 1048576]"), std::string::npos) << zero;
}

// pbrt-v4's ReportUnused: every flag given that the method does not read is refused, its own
// default value included, naming the flag, the method and the methods that read it.
TEST(MethodRegistry, EveryFlagGivenThatTheMethodDoesNotReadIsRefused) {
    RenderSettings s;
    s.method = "full";
    s.method_flags.set("rows", "300");  // mrcs's default
    EXPECT_EQ(refusal(s), "--rows is not read by --method full (it is read by mrcs)");
    s.method = "mrcs";
    EXPECT_EQ(refusal(s), "");
    s.method_flags.set("lightcuts-error", "0.1");
    EXPECT_EQ(refusal(s), "--lightcuts-error is not read by --method mrcs (it is read by lightcuts)");
    s.method_flags = {};
    s.method_flags.set("seeds", "1");
    s.method = "random";
    EXPECT_EQ(refusal(s), "--seeds is not read by --method random (it is read by mrcs or lightslice)");
    // The shared settings: the VPL ones and the outputs made from VPLs are not the path tracer's.
    s = RenderSettings{};
    s.method = "path";
    s.given = {"width", "spp", "seed", "env-color", "reference"};
    EXPECT_EQ(refusal(s), "");
    for (const char* vpl_flag : {"levels", "hemicube", "clamp-distance", "bias-compensation", "env-lights", "aovs",
                                 "overlay"}) {
        s.given = {"width", vpl_flag};
        EXPECT_EQ(refusal(s), "--" + std::string(vpl_flag) + " is not read by --method path (it is read by " +
                                  method_names(MethodInput::Vpls) + ")");
    }
}

}  // namespace
}  // namespace mrcs
