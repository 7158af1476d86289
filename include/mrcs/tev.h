// A render shown in tev (Tom94/tev, the HDR image viewer) as it goes, over tev's IPC protocol
// (docs/DESIGN.md section 19): `--tev [HOST:]PORT` creates the image there, with the EXR's layers,
// updates it block by block as the render finishes them, and sends the whole image at the end. The
// viewer never fails a render: nothing listening, or a connection lost, is one warning and the
// render goes on without it.
#pragma once

#include "mrcs/flag_checks.h"
#include "mrcs/render_observer.h"

#include <memory>
#include <string>
#include <vector>

namespace mrcs {

constexpr int kTevDefaultPort = 14158;  // tev's own default

// --tev's value: PORT (on 127.0.0.1), or HOST:PORT ([ADDRESS]:PORT for IPv6), the port in
// [1, 65535]; written canonically as HOST:PORT.
FlagCheck tev_address_check();

// One connection to a tev. The packets are queued by any thread and sent in order by a thread of the
// stream's own, which also connects (within a few seconds), so that no caller waits on the viewer.
// When it cannot connect, or a send fails or stalls for seconds, it logs one warning and drops what
// is queued and every later packet.
class TevStream {
public:
    explicit TevStream(const std::string& address);  // as tev_address_check writes it
    ~TevStream();  // sends what is queued, then closes the connection
    TevStream(const TevStream&) = delete;
    TevStream& operator=(const TevStream&) = delete;

    // An image of these channels, all zero, that replaces one of the same name, shown at once.
    void create_image(const std::string& name, int width, int height, const std::vector<std::string>& channels);
    // The channels of `block`: `values` interleaved, channel c of the block's pixel p (row by row) at
    // p * channels.size() + c. `droppable`: left out when the queue is full (what a later whole image
    // repeats), rather than waited for.
    void update_image(const std::string& name, const PixelBlock& block, const std::vector<std::string>& channels,
                      const std::vector<float>& values, bool droppable);

private:
    struct Sender;
    std::unique_ptr<Sender> sender_;
};

// The observer that shows a render in tev as image `name`: created at begin() with R, G, B and the
// layers known then (the EXR's channel names: emission.R, ..., depth.Z), each finished block's R, G
// and B, and at image_done() the whole image with its layers, the image created anew first when
// those are channels it has not.
class TevObserver final : public RenderObserver {
public:
    TevObserver(const std::string& address, std::string name);
    void begin(int width, int height, const std::vector<ImageLayer>& layers) override;
    void block_done(const PixelBlock& block, const std::vector<Color>& rgb) override;
    void image_done(const Image& image, const std::vector<ImageLayer>& layers) override;

private:
    void send(const Image* image, const std::vector<ImageLayer>& layers);

    TevStream stream_;
    std::string name_;
    int width_ = 0, height_ = 0;
    std::vector<std::string> channels_;  // the image's in tev
};

}  // namespace mrcs
