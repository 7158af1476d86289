// The one description of the shared settings (settings.h, docs/DESIGN.md section 6): each setting
// changed in turn, read from the description itself, moves exactly the cache keys it is a member
// of, and a change that makes another VPL set or other gather points always moves their key, so a
// setting dropped from a key's membership fails here instead of reusing a stale set in a batch.
#include "mrcs/settings.h"

#include "mrcs/common.h"
#include "mrcs/method.h"
#include "mrcs/prepare.h"
#include "test_scenes.h"

#include <gtest/gtest.h>

#include <cstring>

namespace mrcs {
namespace {

// A small render with a sky, so that every sky setting means something.
RenderArgs base_args() {
    RenderArgs a;
    RenderSettings& s = a.settings;
    s.scene = test::scene_path("holed_wall");  // two cameras
    s.width = 8;
    s.height = 6;
    s.vpl.area_samples = 4;
    s.vpl.hemicube = {2};
    s.vpl.sun_grid = 2;
    s.env_color = {0.5, 0.5, 0.5};
    s.vpl.env_lights = 2;
    s.vpl.env_grid = 2;
    return a;
}

// Another value of the setting than it has in `a`, as text its check takes.
std::string other_value(const Setting& s, const RenderArgs& a) {
    const std::string now = s.get(a);
    std::vector<std::string> candidates;
    switch (s.check.kind) {
    case FlagKind::Bool: candidates = {now == "true" ? "false" : "true"}; break;
    case FlagKind::Enum: candidates = s.check.choices; break;
    case FlagKind::IntList: candidates = {"4,2", "2"}; break;
    case FlagKind::Rgb: candidates = {"0.25,0.5,1"}; break;
    case FlagKind::Int: {
        const long long v = now.empty() ? 0 : std::stoll(now);
        candidates = {std::to_string(v + 1), std::to_string(v - 1), "1", "2"};
        break;
    }
    case FlagKind::Float: candidates = {"0.5", "0.25", "2"}; break;
    case FlagKind::File:
        candidates = {s.name == "env" ? std::string(MRCS_SCENES_DIR) + "/sky.hdr" : test::scene_path("cornell_box")};
        break;
    case FlagKind::Text: candidates = {"1", "other.exr"}; break;
    }
    for (std::string c : candidates)
        if (s.check.check(c).empty() && c != now) return c;
    ADD_FAILURE() << "no other value for --" << s.name;
    return now;
}

struct Prepared {
    std::string keys[4];  // scene, sky, VPL set, gather points
    std::shared_ptr<const VplSet> vpls;
    std::shared_ptr<const GatherPoints> gather;
};

Prepared prepare_fresh(const RenderSettings& s) {
    RenderCache cache;  // nothing shared between the two renders compared
    PreparedInput in = prepare(s, true, [](const Scene&, const ImageCamera&) {}, cache, Ranks::self());
    return {{cache_key(s, kSceneKey), cache_key(s, kSkyKey), in.vpl_key, in.gather_key}, in.vpls, in.gather};
}

template <class T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

bool same_vpls(const VplSet& a, const VplSet& b) {
    if (a.vpls.size() != b.vpls.size()) return false;
    for (size_t i = 0; i < a.vpls.size(); ++i) {
        const Vpl &x = a.vpls[i], &y = b.vpls[i];
        if (x.position != y.position || x.normal != y.normal || x.flux != y.flux || x.kind != y.kind ||
            x.level != y.level)
            return false;
    }
    return true;
}

bool same_gather(const GatherPoints& a, const GatherPoints& b) {
    return a.width == b.width && a.height == b.height && same_bytes(a.position, b.position) &&
           same_bytes(a.weight, b.weight) && same_bytes(a.pixel, b.pixel) && same_bytes(a.emission, b.emission);
}

TEST(Settings, EachSettingMovesExactlyTheCacheKeysItEntersAndEveryKeyOfWhatItChanges) {
    const RenderArgs base = base_args();
    const Prepared before = prepare_fresh(base.settings);
    const CacheKey keys[4] = {kSceneKey, kSkyKey, kVplKey, kGatherKey};
    for (const Setting& s : settings()) {
        RenderArgs changed = base;
        if (s.name == "env") changed.settings.env_color.clear();  // --env and --env-color exclude each other
        set_setting(changed, s, other_value(s, base));
        if (s.name == "env-color") changed.settings.env.clear();
        const Prepared after = prepare_fresh(changed.settings);
        for (int k = 0; k < 4; ++k)
            EXPECT_EQ(after.keys[k] != before.keys[k], (s.keys & keys[k]) != 0) << "--" << s.name << ", key " << k;
        // What the keys stand for: another VPL set or other gather points under the same key would be
        // reused stale by the next run of a batch.
        if (!same_vpls(*after.vpls, *before.vpls)) EXPECT_NE(after.keys[2], before.keys[2]) << "--" << s.name;
        if (!same_gather(*after.gather, *before.gather)) EXPECT_NE(after.keys[3], before.keys[3]) << "--" << s.name;
    }
}

// The sky's settings mean nothing without a sky: they leave the keys alone then, so runs without
// one share their sets whatever --env-lights says.
TEST(Settings, WithoutASkyTheSkySettingsEnterNoKey) {
    RenderSettings a = base_args().settings;
    a.env_color.clear();
    RenderSettings b = a;
    b.vpl.env_lights = 99;
    b.vpl.env_grid = 7;
    b.env_scale = 3.0;
    for (CacheKey key : {kSkyKey, kVplKey, kGatherKey}) EXPECT_EQ(cache_key(a, key), cache_key(b, key));
}

// The report names each setting a method reads, as the description writes it back, and no other.
TEST(Settings, TheReportsParametersAreTheSettingsTheMethodReads) {
    RenderArgs a = base_args();
    for (const MethodEntry* entry : methods()) {
        a.settings.method = entry->name;
        const nlohmann::json p = a.settings.to_json(*make_method(a.settings, a.outputs));
        for (const Setting& s : settings())
            EXPECT_EQ(p.contains(s.name), s.parameter && s.read_by(*entry) && !s.value(a).is_null())
                << entry->name << " --" << s.name;
        EXPECT_EQ(p["env-color"], (nlohmann::json{0.5, 0.5, 0.5}));
        EXPECT_EQ(p["spp"], 1);
    }
}

// --edge-spp is at least --spp, so it must take every --spp there is.
TEST(Settings, EdgeSppTakesEverySpp) {
    const FlagCheck& spp = find_setting("spp")->check;
    const FlagCheck& edge_spp = find_setting("edge-spp")->check;
    std::string top = "16777216", past = "16777217";
    EXPECT_EQ(spp.check(top), "");
    EXPECT_NE(spp.check(past), "");
    EXPECT_EQ(edge_spp.check(top), "") << "--spp " << top << " takes no --edge-spp";
}

}  // namespace
}  // namespace mrcs
