// --tev (docs/DESIGN.md section 19): a render streamed to a stand-in for tev on localhost, which
// decodes the packets as tev's Ipc.cpp reads them (written here again, not through tev.cpp's
// writer) and rebuilds the image. The blocks alone must make the image the EXR holds, bit for bit,
// and the whole stream every channel of the EXR; a tev that is not there, or goes, is one warning.
#include "mrcs/tev.h"

#include "mrcs/image_io.h"
#include "mrcs/log.h"
#include "mrcs/pipeline.h"
#include "mrcs/settings.h"
#include "test_scenes.h"

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>

namespace mrcs {
namespace {

namespace fs = std::filesystem;

// A loopback TCP server on a free port: accepts one client and keeps every byte it sends until it
// closes (or, with `reset`, resets the connection after its first packet, as a tev that quits).
class Listener {
public:
    explicit Listener(bool reset = false) {
        fd_ = socket(AF_INET, SOCK_STREAM, 0);
        sockaddr_in addr{};
        addr.sin_family = AF_INET;
        addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        addr.sin_port = 0;
        EXPECT_EQ(bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
        EXPECT_EQ(listen(fd_, 1), 0);
        socklen_t size = sizeof addr;
        getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &size);
        port_ = ntohs(addr.sin_port);
        thread_ = std::thread([this, reset] {
            const int client = accept(fd_, nullptr, nullptr);
            if (client < 0) return;
            uint8_t buffer[1 << 16];
            for (ssize_t n; (n = recv(client, buffer, sizeof buffer, 0)) > 0;) {
                bytes_.insert(bytes_.end(), buffer, buffer + n);
                if (reset && bytes_.size() >= 4 && bytes_.size() >= (bytes_[0] | bytes_[1] << 8 | bytes_[2] << 16)) {
                    const linger abort{1, 0};  // a reset, not an orderly close
                    setsockopt(client, SOL_SOCKET, SO_LINGER, &abort, sizeof abort);
                    break;
                }
            }
            close(client);
        });
    }
    ~Listener() {
        if (thread_.joinable()) thread_.join();
        close(fd_);
    }
    int port() const { return port_; }
    // Every byte received, once the client has closed.
    const std::vector<uint8_t>& bytes() {
        if (thread_.joinable()) thread_.join();
        return bytes_;
    }

private:
    int fd_ = -1, port_ = 0;
    std::thread thread_;
    std::vector<uint8_t> bytes_;
};

// A port nothing listens on: bound, then released.
int free_port() {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
    socklen_t size = sizeof addr;
    getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &size);
    close(fd);
    return ntohs(addr.sin_port);
}

// tev's reading of a packet (include/tev/Ipc.h, IpcPacket::IStream: little-endian, bools one byte,
// strings to their NUL).
struct Reader {
    const std::vector<uint8_t>& b;
    size_t at, end;
    uint64_t little_endian(int bytes) {
        if (at + bytes > end) throw std::runtime_error("read beyond the packet");
        uint64_t v = 0;
        for (int k = 0; k < bytes; ++k) v |= uint64_t(b[at++]) << (8 * k);
        return v;
    }
    uint8_t u8() { return static_cast<uint8_t>(little_endian(1)); }
    int32_t i32() { return static_cast<int32_t>(little_endian(4)); }
    int64_t i64() { return static_cast<int64_t>(little_endian(8)); }
    float f32() {
        const uint32_t bits = static_cast<uint32_t>(little_endian(4));
        float v;
        std::memcpy(&v, &bits, sizeof v);
        return v;
    }
    std::string str() {
        std::string s;
        while (true) {
            const char c = static_cast<char>(u8());
            if (c == '\0') return s;
            s.push_back(c);
        }
    }
};

struct Created {
    bool grab_focus;
    std::string name;
    int width, height;
    std::vector<std::string> channels;
};

struct Update {
    bool grab_focus;
    std::string name;
    std::vector<std::string> channels;
    int x, y, width, height;
    std::vector<int64_t> offsets, strides;
    std::vector<float> data;
};

// The stream as tev's IpcPacket::interpretAs... reads it: CreateImage (4) and UpdateImageV3 (6),
// in order, every packet's length its own, nothing left over.
struct Stream {
    std::vector<uint8_t> types;
    std::vector<Created> created;
    std::vector<Update> updates;
    std::vector<int> update_after_create;  // per update, how many CreateImage came before it
};

Stream decode(const std::vector<uint8_t>& bytes) {
    Stream s;
    for (size_t at = 0; at < bytes.size();) {
        Reader length{bytes, at, bytes.size()};
        const uint32_t size = static_cast<uint32_t>(length.little_endian(4));
        EXPECT_GE(size, 5u);
        EXPECT_LE(at + size, bytes.size()) << "a packet cut short";
        Reader r{bytes, at + 4, at + size};
        const uint8_t type = r.u8();
        s.types.push_back(type);
        if (type == 4) {
            Created c;
            c.grab_focus = r.u8() == 1;
            c.name = r.str();
            c.width = r.i32();
            c.height = r.i32();
            c.channels.resize(r.i32());
            for (std::string& name : c.channels) name = r.str();
            s.created.push_back(c);
        } else if (type == 6) {
            Update u;
            u.grab_focus = r.u8() == 1;
            u.name = r.str();
            u.channels.resize(r.i32());
            for (std::string& name : u.channels) name = r.str();
            u.x = r.i32();
            u.y = r.i32();
            u.width = r.i32();
            u.height = r.i32();
            for (size_t c = 0; c < u.channels.size(); ++c) u.offsets.push_back(r.i64());
            for (size_t c = 0; c < u.channels.size(); ++c) u.strides.push_back(r.i64());
            // tev's size check: the largest offset + (pixels - 1) stride + 1 floats, all there.
            size_t floats = 0;
            const size_t pixels = static_cast<size_t>(u.width) * u.height;
            for (size_t c = 0; c < u.channels.size(); ++c)
                floats = std::max<size_t>(floats, u.offsets[c] + (pixels - 1) * u.strides[c] + 1);
            for (size_t k = 0; k < floats; ++k) u.data.push_back(r.f32());
            s.updates.push_back(u);
            s.update_after_create.push_back(static_cast<int>(s.created.size()));
        } else {
            ADD_FAILURE() << "unexpected packet type " << int(type);
        }
        EXPECT_EQ(r.at, r.end) << "packet of type " << int(type) << " has bytes left over";
        at += size;
    }
    return s;
}

// What tev shows: per channel, width x height floats; a CreateImage starts it again at zero, an
// update writes its channels of its rectangle (channels the image lacks fail the test).
struct Shown {
    int width = 0, height = 0;
    std::map<std::string, std::vector<float>> channels;

    void create(const Created& c) {
        width = c.width;
        height = c.height;
        channels.clear();
        for (const std::string& name : c.channels) channels[name].assign(static_cast<size_t>(width) * height, 0.0f);
    }
    void apply(const Update& u) {
        ASSERT_GE(u.x, 0);
        ASSERT_GE(u.y, 0);
        ASSERT_LE(u.x + u.width, width);
        ASSERT_LE(u.y + u.height, height);
        for (size_t c = 0; c < u.channels.size(); ++c) {
            ASSERT_TRUE(channels.count(u.channels[c])) << u.channels[c] << " is not a channel of the image";
            std::vector<float>& values = channels[u.channels[c]];
            for (int y = 0; y < u.height; ++y)
                for (int x = 0; x < u.width; ++x) {
                    const size_t p = static_cast<size_t>(y) * u.width + x;
                    values[static_cast<size_t>(u.y + y) * width + u.x + x] = u.data[u.offsets[c] + p * u.strides[c]];
                }
        }
    }
};

// The image tev shows after the whole stream, and after its blocks alone (the updates of R, G and
// B only, made after the last CreateImage but one: while the method rendered).
struct Rebuilt {
    Shown all, blocks;
    size_t block_count = 0;
};

Rebuilt rebuild(const Stream& s) {
    Rebuilt r;
    EXPECT_FALSE(s.created.empty());
    if (s.created.empty()) return r;
    r.blocks.create(s.created.front());
    for (size_t k = 0; k < s.updates.size(); ++k)
        if (s.updates[k].channels == std::vector<std::string>{"R", "G", "B"} && s.update_after_create[k] == 1 &&
            s.updates[k].width * s.updates[k].height < r.blocks.width * r.blocks.height) {
            r.blocks.apply(s.updates[k]);
            ++r.block_count;
        }
    size_t next = 0;
    for (size_t c = 0; c < s.created.size(); ++c) {
        r.all.create(s.created[c]);
        for (; next < s.updates.size() && s.update_after_create[next] == static_cast<int>(c + 1); ++next)
            r.all.apply(s.updates[next]);
    }
    return r;
}

// Every channel of the EXR, by name, as the file holds it.
std::map<std::string, std::vector<float>> exr_channels(const std::string& path) {
    std::map<std::string, std::vector<float>> channels;
    for (const ImageLayer& l : read_layers(path).layers) {
        const std::vector<std::string> names =
            l.name == "RGB" ? std::vector<std::string>{"R", "G", "B"} : channel_names(l);
        const size_t pixels = l.data.size() / l.channels;
        for (int k = 0; k < l.channels; ++k) {
            std::vector<float>& v = channels[names[k]];
            for (size_t p = 0; p < pixels; ++p) v.push_back(l.data[p * l.channels + k]);
        }
    }
    return channels;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// Warnings, caught for the test's life.
class Warnings {
public:
    Warnings() {
        set_log_sink([this](LogLevel level, const std::string& message) {
            const std::lock_guard<std::mutex> lock(mutex_);
            if (level == LogLevel::Warning) seen_.push_back(message);
        });
    }
    ~Warnings() { set_log_sink(nullptr); }
    std::vector<std::string> seen() {
        const std::lock_guard<std::mutex> lock(mutex_);
        return seen_;
    }

private:
    std::mutex mutex_;
    std::vector<std::string> seen_;
};

RenderArgs small_render(const std::string& method, const std::string& exr) {
    RenderArgs a;
    a.settings.scene = test::scene_path("cornell_box");
    a.settings.width = 20;  // tiles of 8 x 8 cut at the image's edges: 3 x 3; the light in view
    a.settings.height = 22;
    a.settings.vpl.area_samples = 8;
    a.settings.vpl.hemicube = {4};
    a.settings.method = method;
    a.outputs.exr = exr;
    return a;
}

struct Streamed {
    Stream stream;
    Rebuilt rebuilt;
    std::map<std::string, std::vector<float>> exr;
};

Streamed render_streamed(RenderArgs args) {
    Listener listener;
    set_setting(args, *find_setting("tev"), std::to_string(listener.port()));
    EXPECT_EQ(args.outputs.tev, "127.0.0.1:" + std::to_string(listener.port()));
    RenderCache cache;
    run_render(args.settings, args.outputs, cache, Ranks::self());
    Streamed s;
    s.stream = decode(listener.bytes());
    s.rebuilt = rebuild(s.stream);
    s.exr = exr_channels(args.outputs.exr);
    return s;
}

fs::path temp_dir() {
    const fs::path dir = fs::temp_directory_path() / ("mrcs_test_tev_" + std::to_string(getpid()));
    fs::create_directories(dir);
    return dir;
}

TEST(Tev, AddressesAreCheckedAndWrittenAsHostColonPort) {
    const FlagCheck check = tev_address_check();
    const std::pair<std::string, std::string> good[] = {{"14158", "127.0.0.1:14158"},
                                                        {"localhost:080", "localhost:80"},
                                                        {"10.0.0.2:65535", "10.0.0.2:65535"},
                                                        {"[::1]:14158", "[::1]:14158"}};
    for (auto [text, canonical] : good) {
        EXPECT_EQ(check.check(text), "") << text;
        EXPECT_EQ(text, canonical);
    }
    for (std::string bad : {"", "0", "65536", "host:", ":14158", "host:port", "::1:14158", "[::1]14158", "a b:1"})
        EXPECT_NE(check.check(bad), "") << "'" << bad << "' taken";
    RenderArgs args;
    try {
        set_setting(args, *find_setting("tev"), "70000");
        ADD_FAILURE() << "--tev 70000 taken";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("--tev"), std::string::npos) << e.what();
    }
}

TEST(Tev, TheStreamCreatesTheImageWithTheExrsLayersAndItsBlocksAndWholeImageAreTheExrsBits) {
    const fs::path dir = temp_dir();
    RenderArgs args = small_render("full", (dir / "full.exr").string());
    args.outputs.aovs = true;
    const Streamed s = render_streamed(args);
    ASSERT_EQ(s.stream.created.size(), 1u) << "the final image has the channels it was created with";
    const Created& c = s.stream.created.front();
    EXPECT_TRUE(c.grab_focus);
    EXPECT_EQ(c.name, args.outputs.exr);
    EXPECT_EQ(c.width, 20);
    EXPECT_EQ(c.height, 22);
    const std::vector<std::string> channels = {"R",        "G",        "B",        "emission.R", "emission.G",
                                               "emission.B", "albedo.R", "albedo.G", "albedo.B",   "normal.R",
                                               "normal.G", "normal.B", "depth.Z"};
    EXPECT_EQ(c.channels, channels);
    EXPECT_EQ(s.stream.types.front(), 4) << "created before any update";
    for (const Update& u : s.stream.updates) {
        EXPECT_EQ(u.name, c.name);
        EXPECT_FALSE(u.grab_focus);
    }
    EXPECT_EQ(s.rebuilt.block_count, 9u) << "one update per 8 x 8 tile";
    const std::vector<float>& emission = s.exr.at("emission.R");
    ASSERT_GT(*std::max_element(emission.begin(), emission.end()), 0.0f) << "the light is seen";
    // Without bias compensation the tiles are the image: each as it was finished.
    for (const char* rgb : {"R", "G", "B"})
        EXPECT_TRUE(same_bits(s.rebuilt.blocks.channels.at(rgb), s.exr.at(rgb))) << rgb;
    ASSERT_EQ(s.rebuilt.all.channels.size(), s.exr.size());
    for (const auto& [name, values] : s.exr) EXPECT_TRUE(same_bits(s.rebuilt.all.channels.at(name), values)) << name;
    fs::remove_all(dir);
}

TEST(Tev, EveryMethodsBlocksMakeItsImage) {
    const fs::path dir = temp_dir();
    for (const std::string method : {"mrcs", "random", "lightcuts", "lightslice", "path"}) {
        RenderArgs args = small_render(method, (dir / (method + ".exr")).string());
        if (method == "mrcs" || method == "random" || method == "lightslice")
            args.settings.method_flags.set("columns", "6");
        if (method == "mrcs") args.settings.method_flags.set("rows", "8");
        if (method == "lightslice") args.settings.method_flags.set("slices", "8");
        const Streamed s = render_streamed(args);
        EXPECT_GT(s.rebuilt.block_count, 0u) << method;
        for (const char* rgb : {"R", "G", "B"})
            EXPECT_TRUE(same_bits(s.rebuilt.blocks.channels.at(rgb), s.exr.at(rgb))) << method << " " << rgb;
        ASSERT_EQ(s.rebuilt.all.channels.size(), s.exr.size()) << method;
        for (const auto& [name, values] : s.exr)
            EXPECT_TRUE(same_bits(s.rebuilt.all.channels.at(name), values)) << method << " " << name;
    }
    fs::remove_all(dir);
}

TEST(Tev, AProgressiveRenderShowsItsFirstPassBlockByBlockThenTheMeanAfterEachPass) {
    const fs::path dir = temp_dir();
    RenderArgs args = small_render("full", (dir / "passes.exr").string());
    set_setting(args, *find_setting("passes"), "3");
    const Streamed s = render_streamed(args);
    EXPECT_EQ(s.rebuilt.block_count, 9u) << "the first pass's 8 x 8 tiles, and no later pass's";
    std::vector<const Update*> means;  // whole images of R, G and B alone: the mean after a pass
    for (const Update& u : s.stream.updates)
        if (u.channels == std::vector<std::string>{"R", "G", "B"} && u.width == 20 && u.height == 22)
            means.push_back(&u);
    ASSERT_EQ(means.size(), 3u) << "one mean per pass";
    EXPECT_FALSE(same_bits(means[0]->data, means[2]->data)) << "each pass moves the mean";
    std::vector<float> rgb;  // the EXR's, interleaved as the update carries it
    for (size_t p = 0; p < s.exr.at("R").size(); ++p)
        for (const char* c : {"R", "G", "B"}) rgb.push_back(s.exr.at(c)[p]);
    EXPECT_TRUE(same_bits(means[2]->data, rgb)) << "the last mean is the image";
    ASSERT_EQ(s.rebuilt.all.channels.size(), s.exr.size());
    for (const auto& [name, values] : s.exr) EXPECT_TRUE(same_bits(s.rebuilt.all.channels.at(name), values)) << name;
    fs::remove_all(dir);
}

TEST(Tev, CameraRayMethodsGetTheirLayersAtTheEndByCreatingTheImageAgain) {
    const fs::path dir = temp_dir();
    const Streamed s = render_streamed(small_render("path", (dir / "path.exr").string()));
    ASSERT_EQ(s.stream.created.size(), 2u);
    EXPECT_EQ(s.stream.created[0].channels, (std::vector<std::string>{"R", "G", "B"}));
    EXPECT_EQ(s.stream.created[1].channels,
              (std::vector<std::string>{"R", "G", "B", "emission.R", "emission.G", "emission.B"}));
    // Runs of 64 pixels in raster order, each cut at the ends of rows: 4 + 4 + 4 + 4 + 4 + 4 + 3 pieces.
    EXPECT_EQ(s.rebuilt.block_count, 27u);
    fs::remove_all(dir);
}

TEST(Tev, NoTevListeningIsOneWarningAndTheRenderIsWritten) {
    const fs::path dir = temp_dir();
    RenderArgs args = small_render("full", (dir / "alone.exr").string());
    set_setting(args, *find_setting("tev"), std::to_string(free_port()));
    Warnings warnings;
    RenderCache cache;
    run_render(args.settings, args.outputs, cache, Ranks::self());
    EXPECT_TRUE(fs::exists(args.outputs.exr));
    const std::vector<std::string> seen = warnings.seen();
    ASSERT_EQ(seen.size(), 1u);
    EXPECT_NE(seen[0].find("--tev " + args.outputs.tev + ": cannot connect to tev"), std::string::npos) << seen[0];
    fs::remove_all(dir);
}

TEST(Tev, ALostConnectionIsOneWarningAndEveryLaterPacketDropped) {
    Warnings warnings;
    {
        Listener quits(true);
        TevStream stream("127.0.0.1:" + std::to_string(quits.port()));
        stream.create_image("lost", 64, 64, {"R", "G", "B"});
        EXPECT_GT(quits.bytes().size(), 0u) << "connected";  // and then the tev is gone
        const std::vector<float> values(64 * 64 * 3, 1.0f);
        for (int k = 0; k < 200; ++k) stream.update_image("lost", PixelBlock{0, 0, 64, 64}, {"R", "G", "B"}, values, k % 2);
    }
    const std::vector<std::string> seen = warnings.seen();
    ASSERT_EQ(seen.size(), 1u);
    EXPECT_NE(seen[0].find("the connection to tev was lost"), std::string::npos) << seen[0];
}

TEST(Tev, TheViewerIsInNoCacheKeyNorTheReportsParameters) {
    const Setting& tev = *find_setting("tev");
    EXPECT_EQ(tev.keys, 0u);
    EXPECT_FALSE(tev.parameter);
    const nlohmann::json all = settings_json();
    const auto it = std::find_if(all.begin(), all.end(), [](const nlohmann::json& s) { return s["name"] == "tev"; });
    ASSERT_NE(it, all.end());
    EXPECT_EQ((*it)["methods"].size(), methods().size()) << "every method reads it";
}

}  // namespace
}  // namespace mrcs
