#include "mrcs/tev.h"

#include "mrcs/log.h"

#include <fcntl.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <mutex>
#include <thread>

namespace mrcs {

namespace {

constexpr int kConnectMilliseconds = 3000;
constexpr int kSendTimeoutSeconds = 5;            // a tev that reads nothing for this long is lost
constexpr size_t kMaxQueuedBytes = size_t(64) << 20;  // beyond it, blocks are dropped and whole images wait
constexpr size_t kStripBytes = size_t(8) << 20;   // a whole image goes in strips of rows up to this size

struct HostPort {
    std::string host, port;
};

// "PORT", "HOST:PORT" or "[ADDRESS]:PORT"; an empty `error` when it is one of them.
HostPort split_address(const std::string& text, std::string& error) {
    HostPort a;
    const size_t colon = text.rfind(':');
    if (colon == std::string::npos) {
        a = {"127.0.0.1", text};
    } else if (!text.empty() && text[0] == '[') {
        if (colon < 2 || text[colon - 1] != ']') error = "an IPv6 address goes in brackets: [ADDRESS]:PORT";
        else a = {text.substr(1, colon - 2), text.substr(colon + 1)};
    } else {
        a = {text.substr(0, colon), text.substr(colon + 1)};
        if (a.host.find(':') != std::string::npos) error = "an IPv6 address goes in brackets: [ADDRESS]:PORT";
    }
    if (!error.empty()) return a;
    if (a.host.empty()) error = "no host name";
    else if (std::any_of(a.host.begin(), a.host.end(), [](char c) { return c <= ' '; }))
        error = "a host name has no spaces";
    const bool digits = !a.port.empty() && a.port.size() <= 5 &&
                        std::all_of(a.port.begin(), a.port.end(), [](char c) { return c >= '0' && c <= '9'; });
    if (error.empty() && (!digits || std::stoi(a.port) < 1 || std::stoi(a.port) > 65535))
        error = "the port must be a whole number in [1, 65535]";
    if (error.empty()) a.port = std::to_string(std::stoi(a.port));
    return a;
}

std::string canonical(const HostPort& a) {
    return (a.host.find(':') != std::string::npos ? "[" + a.host + "]" : a.host) + ":" + a.port;
}

// tev's IPC packets, as tev itself writes and reads them (Tom94/tev, include/tev/Ipc.h, the
// IpcPacket's OStream and IStream, and src/Ipc.cpp, IpcPacket::setCreateImage and setUpdateImage; pbrt-v4's src/pbrt/util/display.cpp writes the same): the packet's length as a
// uint32, these 4 bytes included, then its type as one byte and its fields: integers and floats
// little-endian, a bool one byte (0 or 1), a string its bytes and a NUL.
enum PacketType : uint8_t { kCreateImage = 4, kUpdateImageV3 = 6 };

class PacketWriter {
public:
    explicit PacketWriter(PacketType type) : bytes_(4, 0) { bytes_.push_back(type); }
    PacketWriter& boolean(bool v) { return little_endian(v ? 1u : 0u, 1); }
    PacketWriter& int32(int32_t v) { return little_endian(static_cast<uint32_t>(v), 4); }
    PacketWriter& int64(int64_t v) { return little_endian(static_cast<uint64_t>(v), 8); }
    PacketWriter& float32(float v) {
        uint32_t bits;
        std::memcpy(&bits, &v, sizeof bits);
        return little_endian(bits, 4);
    }
    PacketWriter& text(const std::string& s) {
        bytes_.insert(bytes_.end(), s.begin(), s.end());
        bytes_.push_back(0);
        return *this;
    }
    std::vector<uint8_t> finish() {
        const uint32_t size = static_cast<uint32_t>(bytes_.size());
        for (int k = 0; k < 4; ++k) bytes_[k] = static_cast<uint8_t>(size >> (8 * k));
        return std::move(bytes_);
    }

private:
    PacketWriter& little_endian(uint64_t v, int bytes) {
        for (int k = 0; k < bytes; ++k) bytes_.push_back(static_cast<uint8_t>(v >> (8 * k)));
        return *this;
    }
    std::vector<uint8_t> bytes_;
};

// A connected TCP socket, or -1 with `error` set: each address of the host tried in turn, each for
// at most kConnectMilliseconds; sends then block for at most kSendTimeoutSeconds.
int connect_to(const HostPort& a, std::string& error) {
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    addrinfo* list = nullptr;
    if (const int rc = getaddrinfo(a.host.c_str(), a.port.c_str(), &hints, &list); rc != 0) {
        error = gai_strerror(rc);
        return -1;
    }
    int fd = -1;
    for (const addrinfo* ai = list; ai && fd < 0; ai = ai->ai_next) {
        fd = socket(ai->ai_family, ai->ai_socktype | SOCK_CLOEXEC | SOCK_NONBLOCK, ai->ai_protocol);
        if (fd < 0) {
            error = std::strerror(errno);
            continue;
        }
        int failure = connect(fd, ai->ai_addr, ai->ai_addrlen) == 0 ? 0 : errno;
        if (failure == EINPROGRESS) {
            pollfd p{fd, POLLOUT, 0};
            const int ready = poll(&p, 1, kConnectMilliseconds);
            socklen_t size = sizeof failure;
            if (ready == 0) failure = ETIMEDOUT;
            else if (ready < 0) failure = errno;
            else getsockopt(fd, SOL_SOCKET, SO_ERROR, &failure, &size);
        }
        if (failure != 0) {
            error = std::strerror(failure);
            close(fd);
            fd = -1;
            continue;
        }
        fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) & ~O_NONBLOCK);
        const timeval timeout{kSendTimeoutSeconds, 0};
        setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &timeout, sizeof timeout);
    }
    freeaddrinfo(list);
    return fd;
}

bool send_all(int fd, const std::vector<uint8_t>& bytes, std::string& error) {
    for (size_t sent = 0; sent < bytes.size();) {
        // MSG_NOSIGNAL: a closed tev is an error here, not a SIGPIPE that ends the process.
        const ssize_t n = send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
        if (n >= 0) {
            sent += static_cast<size_t>(n);
        } else if (errno != EINTR) {
            error = errno == EAGAIN || errno == EWOULDBLOCK
                        ? "it read nothing for " + std::to_string(kSendTimeoutSeconds) + " s"
                        : std::strerror(errno);
            return false;
        }
    }
    return true;
}

std::vector<std::string> with_layers(std::vector<std::string> channels, const std::vector<ImageLayer>& layers) {
    for (const ImageLayer& l : layers)
        for (std::string& name : channel_names(l)) channels.push_back(std::move(name));
    return channels;
}

const std::vector<std::string> kRgb = {"R", "G", "B"};

}  // namespace

FlagCheck tev_address_check() {
    return {[](std::string& value) -> std::string {
                std::string error;
                const HostPort a = split_address(value, error);
                if (!error.empty()) return "'" + value + "': " + error;
                value = canonical(a);
                return "";
            },
            "[HOST:]PORT", FlagKind::Text, {}};
}

struct TevStream::Sender {
    std::string address;  // for the warnings
    HostPort host_port;
    std::mutex mutex;
    std::condition_variable changed;
    std::deque<std::vector<uint8_t>> queue;
    size_t queued = 0;  // bytes queued and being sent
    bool closing = false, failed = false;
    std::thread thread;

    void run() {
        std::string error;
        const int fd = connect_to(host_port, error);
        if (fd < 0) return fail("cannot connect to tev (" + error + ")");
        for (;;) {
            std::vector<uint8_t> packet;
            {
                std::unique_lock<std::mutex> lock(mutex);
                changed.wait(lock, [&] { return closing || !queue.empty(); });
                if (queue.empty()) break;  // closing, everything sent
                packet = std::move(queue.front());
                queue.pop_front();
            }
            const bool sent = send_all(fd, packet, error);
            {
                const std::lock_guard<std::mutex> lock(mutex);
                queued -= packet.size();
            }
            changed.notify_all();
            if (!sent) {
                fail("the connection to tev was lost (" + error + ")");
                break;
            }
        }
        close(fd);
    }

    void fail(const std::string& why) {
        log_warning("--tev " + address + ": " + why + "; the render goes on without it");
        {
            const std::lock_guard<std::mutex> lock(mutex);
            failed = true;
            queue.clear();
            queued = 0;
        }
        changed.notify_all();
    }

    void push(std::vector<uint8_t> packet, bool droppable) {
        {
            std::unique_lock<std::mutex> lock(mutex);
            const size_t size = packet.size();
            if (failed || (droppable && queued + size > kMaxQueuedBytes)) return;
            changed.wait(lock, [&] { return failed || queued == 0 || queued + size <= kMaxQueuedBytes; });
            if (failed) return;
            queued += size;
            queue.push_back(std::move(packet));
        }
        changed.notify_all();
    }
};

TevStream::TevStream(const std::string& address) : sender_(std::make_unique<Sender>()) {
    std::string error;
    sender_->address = address;
    sender_->host_port = split_address(address, error);
    if (!error.empty()) throw Error("--tev '" + address + "': " + error);
    sender_->thread = std::thread([s = sender_.get()] { s->run(); });
}

TevStream::~TevStream() {
    {
        const std::lock_guard<std::mutex> lock(sender_->mutex);
        sender_->closing = true;
    }
    sender_->changed.notify_all();
    sender_->thread.join();
}

void TevStream::create_image(const std::string& name, int width, int height, const std::vector<std::string>& channels) {
    PacketWriter p(kCreateImage);
    p.boolean(true).text(name).int32(width).int32(height).int32(static_cast<int32_t>(channels.size()));  // grab focus
    for (const std::string& c : channels) p.text(c);
    sender_->push(p.finish(), false);
}

void TevStream::update_image(const std::string& name, const PixelBlock& block, const std::vector<std::string>& channels,
                             const std::vector<float>& values, bool droppable) {
    const int64_t n = static_cast<int64_t>(channels.size());
    if (values.size() != static_cast<size_t>(block.width()) * block.height() * channels.size())
        throw Error("internal: a tev update's values do not fit its block and channels");
    PacketWriter p(kUpdateImageV3);
    p.boolean(false).text(name).int32(static_cast<int32_t>(n));  // no focus: the viewer stays where the user put it
    for (const std::string& c : channels) p.text(c);
    p.int32(block.x0).int32(block.y0).int32(block.width()).int32(block.height());
    for (int64_t c = 0; c < n; ++c) p.int64(c);  // channel c's offset: interleaved...
    for (int64_t c = 0; c < n; ++c) p.int64(n);  // ...each channel's stride the channel count
    for (float v : values) p.float32(v);
    sender_->push(p.finish(), droppable);
}

TevObserver::TevObserver(const std::string& address, std::string name) : stream_(address), name_(std::move(name)) {}

void TevObserver::begin(int width, int height, const std::vector<ImageLayer>& layers) {
    width_ = width;
    height_ = height;
    channels_ = with_layers(kRgb, layers);
    stream_.create_image(name_, width_, height_, channels_);
    send(nullptr, layers);
}

void TevObserver::block_done(const PixelBlock& block, const std::vector<Color>& rgb) {
    std::vector<float> values;
    values.reserve(3 * rgb.size());
    for (const Color& c : rgb) values.insert(values.end(), {c.r, c.g, c.b});
    stream_.update_image(name_, block, kRgb, values, true);  // the final image repeats it
}

void TevObserver::image_done(const Image& image, const std::vector<ImageLayer>& layers) {
    const std::vector<std::string> channels = with_layers(kRgb, layers);
    const bool known = std::all_of(channels.begin(), channels.end(), [&](const std::string& c) {
        return std::find(channels_.begin(), channels_.end(), c) != channels_.end();
    });
    if (!known || image.width != width_ || image.height != height_) {
        width_ = image.width;
        height_ = image.height;
        channels_ = channels;
        stream_.create_image(name_, width_, height_, channels_);
    }
    send(&image, layers);
}

// The image's R, G and B (with an image) and the layers' channels, in strips of whole rows.
void TevObserver::send(const Image* image, const std::vector<ImageLayer>& layers) {
    const std::vector<std::string> channels = with_layers(image ? kRgb : std::vector<std::string>{}, layers);
    if (channels.empty() || width_ == 0 || height_ == 0) return;
    const size_t row_bytes = static_cast<size_t>(width_) * channels.size() * sizeof(float);
    const int rows = static_cast<int>(std::clamp<size_t>(kStripBytes / row_bytes, 1, height_));
    for (int y0 = 0; y0 < height_; y0 += rows) {
        const PixelBlock strip{0, y0, width_, std::min(height_, y0 + rows)};
        std::vector<float> values;
        values.reserve(static_cast<size_t>(strip.width()) * strip.height() * channels.size());
        for (size_t p = static_cast<size_t>(strip.y0) * width_; p < static_cast<size_t>(strip.y1) * width_; ++p) {
            if (image) values.insert(values.end(), {image->pixels[p].r, image->pixels[p].g, image->pixels[p].b});
            for (const ImageLayer& l : layers)
                values.insert(values.end(), l.data.begin() + p * l.channels, l.data.begin() + (p + 1) * l.channels);
        }
        stream_.update_image(name_, strip, channels, values, false);
    }
}

}  // namespace mrcs
