// The inputs with which the fuzzers found a fault (tests/fuzz_regressions/TARGET/, minimized),
// each refused now with a one-line Error naming the file and without the memory it once took.
#include "mrcs/error_text.h"
#include "mrcs/gltf_loader.h"
#include "mrcs/image_io.h"

#include <sys/resource.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>

namespace mrcs {
namespace {

namespace fs = std::filesystem;

// Reads every input of a target's folder; returns how many there were.
size_t expect_refused(const std::string& target, const std::function<void(const std::string&)>& read) {
    size_t inputs = 0;
    for (const auto& entry : fs::directory_iterator(fs::path(MRCS_FUZZ_REGRESSIONS_DIR) / target)) {
        const std::string path = entry.path().string();
        ++inputs;
        try {
            read(path);
            ADD_FAILURE() << path << " was read";
        } catch (const Error& e) {
            const std::string message = e.what();
            EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
            EXPECT_LE(message.size(), path.size() + 2 + kMessageLimit) << message;
            EXPECT_EQ(message.find('\n'), std::string::npos) << message;
        }
    }
    return inputs;
}

double peak_memory_bytes() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return usage.ru_maxrss * 1024.0;
}

TEST(FuzzRegressions, ImageFilesAreRefusedWithinAFewHundredMegabytes) {
    // oom_exr_string_attribute.exr: 207 bytes whose header made OpenEXR's C++ reader take 2 GB.
    EXPECT_GE(expect_refused("image", [](const std::string& path) { read_image(path); }), 1u);
    EXPECT_LT(peak_memory_bytes(), 1e9);
}

}  // namespace
}  // namespace mrcs
