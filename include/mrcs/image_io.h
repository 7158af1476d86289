// Image files through OpenImageIO, always written under a temporary name and renamed, so an
// interrupted run never leaves a truncated file behind.
#pragma once

#include "mrcs/image.h"

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace mrcs {

// An extra EXR layer (AOV): channels named NAME.R/G/B (or NAME.Z for one channel).
struct ImageLayer {
    std::string name;
    int channels = 3;
    std::vector<float> data;  // width * height * channels
};
// The layer's channel names in the EXR: NAME.R, NAME.G, NAME.B, or NAME.Z for one channel.
std::vector<std::string> channel_names(const ImageLayer& layer);

// Text attributes of an EXR header, by name; write_exr writes them as `mrcs:NAME`.
using ExrAttributes = std::map<std::string, std::string>;

// 32-bit float RGB EXR, with optional extra layers and header attributes.
void write_exr(const std::string& path, const Image& image, const std::vector<ImageLayer>& layers = {},
               const ExrAttributes& attributes = {});
// 8-bit RGB PNG of already-converted pixels.
void write_png(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb);
// Preview PNG: exposure and sRGB.
void write_preview_png(const std::string& path, const Image& image, float exposure);
// The RGB channels of any image file OpenImageIO reads.
Image read_image(const std::string& path);
// The RGB channels of a file that stores them as floating point (EXR, HDR, float TIFF): linear
// radiance. An Error for integer pixels (PNG, JPEG, 8- or 16-bit TIFF), which hold display values,
// usually sRGB-encoded, that no metric may set against linear ones.
Image read_radiance(const std::string& path);
// The channels NAME.R/G/B of a file (an EXR layer), if it has them.
std::optional<Image> read_image_layer(const std::string& path, const std::string& layer);

// Every channel of an image file, as layers: "RGB" (R,G,B), each layer NAME with channels NAME.R/G/B
// (3 channels), and every other channel alone (1 channel), named by its layer when it is the layer's
// only one (depth.Z as "depth", as write_exr writes it), else by its own name; in the order of
// their first channels in the file.
struct ImageLayers {
    int width = 0, height = 0;
    std::vector<ImageLayer> layers;
    ExrAttributes attributes;  // the header's mrcs:NAME text attributes, by NAME
};
ImageLayers read_layers(const std::string& path);
// The mrcs:NAME text attributes of an image file's header, by NAME, without reading its pixels.
ExrAttributes read_exr_attributes(const std::string& path);

// Calls write(tmp) with a temporary path next to `path` and renames it over `path` on success;
// a device or FIFO (/dev/null) is written directly.
void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write);

}  // namespace mrcs
