// Image files: what read_image refuses before it allocates.
#include "mrcs/image_io.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

namespace mrcs {
namespace {

// A corrupt header can claim any size; the check is the same for an honest one too big for the
// memory, here made small with MRCS_MAX_MEMORY.
TEST(ImageIo, AnImageTooBigForTheMemoryIsRefusedBeforeItIsRead) {
    const std::string path = (std::filesystem::temp_directory_path() / "mrcs_tests" / "image_64x64.exr").string();
    std::filesystem::create_directories(std::filesystem::path(path).parent_path());
    write_exr(path, Image(64, 64, Color(0.5f)));
    EXPECT_EQ(read_image(path).width, 64);
    ASSERT_EQ(setenv("MRCS_MAX_MEMORY", "10000", 1), 0);  // 64 x 64 x (3 floats + a Color) = 98 kB
    try {
        read_image(path);
        ADD_FAILURE() << "read past the memory available";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(path + ": reading this 64x64 image of 3 channels needs 98.3 kB, more than "
                                                    "the 10 kB of memory available"),
                  std::string::npos)
            << e.what();
    }
    unsetenv("MRCS_MAX_MEMORY");
}

}  // namespace
}  // namespace mrcs
