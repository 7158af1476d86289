#include "mrcs/image_io.h"

#include "mrcs/error_text.h"
#include "mrcs/interrupt.h"
#include "mrcs/output_paths.h"
#include "mrcs/resource_guard.h"

#include <OpenImageIO/imageio.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace mrcs {

namespace fs = std::filesystem;

void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write) {
    if (is_special_file(path)) return write(path);  // /dev/null, a FIFO: nothing to rename over
    const fs::path target(path);
    if (target.has_parent_path() && !fs::is_directory(target.parent_path()))
        throw Error(path + ": the folder " + target.parent_path().string() + " does not exist");
    // Keep the extension last: OpenImageIO picks the format from it.
    const fs::path tmp = target.parent_path() /
                         ("." + target.stem().string() + ".tmp" + std::to_string(getpid()) + target.extension().string());
    const InFlightFile in_flight(tmp.string());  // removed if the run is interrupted while writing
    try {
        write(tmp.string());
        fs::rename(tmp, target);
    } catch (...) {
        std::error_code ec;
        fs::remove(tmp, ec);
        throw;
    }
}

namespace {

// In `format` ("openexr", "png") whatever the path's name: a device such as /dev/null has none.
void write_oiio(const std::string& path, const char* format, const OIIO::ImageSpec& spec, const void* data) {
    auto out = OIIO::ImageOutput::create(format);
    if (!out) throw Error(bounded_message(path + ": cannot write " + format + " (" + OIIO::geterror() + ")"));
    if (!out->open(path, spec) || !out->write_image(spec.format, data) || !out->close())
        throw Error(bounded_message(path + ": cannot write image: " + out->geterror()));
}

}  // namespace

std::vector<std::string> channel_names(const ImageLayer& layer) {
    if (layer.channels == 1) return {layer.name + ".Z"};
    return {layer.name + ".R", layer.name + ".G", layer.name + ".B"};
}

void write_exr(const std::string& path, const Image& image, const std::vector<ImageLayer>& layers,
               const ExrAttributes& attributes) {
    int channels = 3;
    for (const ImageLayer& l : layers) channels += l.channels;
    OIIO::ImageSpec spec(image.width, image.height, channels, OIIO::TypeDesc::FLOAT);
    spec.channelnames = {"R", "G", "B"};
    for (const ImageLayer& l : layers)
        for (std::string& name : channel_names(l)) spec.channelnames.push_back(std::move(name));
    spec.attribute("compression", "zip");
    // OpenImageIO stamps files with the current time unless told otherwise; keep runs byte-identical.
    spec.attribute("DateTime", "");
    for (const auto& [name, text] : attributes) spec.attribute("mrcs:" + name, text);
    std::vector<float> data(static_cast<size_t>(image.width) * image.height * channels);
    for (size_t p = 0; p < image.pixels.size(); ++p) {
        float* px = &data[p * channels];
        px[0] = image.pixels[p].r;
        px[1] = image.pixels[p].g;
        px[2] = image.pixels[p].b;
        int c = 3;
        for (const ImageLayer& l : layers)
            for (int k = 0; k < l.channels; ++k) px[c++] = l.data[p * l.channels + k];
    }
    write_atomically(path, [&](const std::string& tmp) { write_oiio(tmp, "openexr", spec, data.data()); });
}

void write_png(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb) {
    OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
    write_atomically(path, [&](const std::string& tmp) { write_oiio(tmp, "png", spec, rgb.data()); });
}

void write_preview_png(const std::string& path, const Image& image, float exposure) {
    write_png(path, image.width, image.height, to_srgb8(image, exposure));
}

namespace {

// The chunks (scanline blocks or tiles) of an EXR's first level: each has an offset-table entry and
// a header of at least 8 bytes in the file. OpenImageIO names the compression; the scanlines a chunk
// holds follow from it (OpenEXR's table).
double exr_chunks(const OIIO::ImageSpec& spec) {
    if (spec.tile_width > 0 && spec.tile_height > 0)
        return std::ceil(static_cast<double>(spec.width) / spec.tile_width) *
               std::ceil(static_cast<double>(spec.height) / spec.tile_height);
    // Scanlines a chunk: one for none, rle and zips ("zips" before "zip": names match by prefix).
    static const std::pair<const char*, int> lines_per_chunk[] = {
        {"zips", 1}, {"zip", 16}, {"pxr24", 16}, {"piz", 32}, {"b44", 32}, {"dwaa", 32}, {"dwab", 256}};
    const std::string compression = spec.get_string_attribute("compression", "none");
    for (const auto& [name, lines] : lines_per_chunk)
        if (compression.rfind(name, 0) == 0) return std::ceil(static_cast<double>(spec.height) / lines);
    return spec.height;
}

// Every channel of a file's first subimage, as float, with the channel names.
struct Channels {
    OIIO::ImageSpec spec;
    std::vector<float> data;
    Image pick(const int index[3]) const {
        Image image(spec.width, spec.height);
        const size_t n = static_cast<size_t>(spec.nchannels);
        for (size_t p = 0; p < image.pixels.size(); ++p)
            image.pixels[p] = Color(data[n * p + index[0]], data[n * p + index[1]], data[n * p + index[2]]);
        return image;
    }
    Image rgb() const {
        const int index[3] = {0, 1, 2};
        return pick(index);
    }
};

ExrAttributes mrcs_attributes(const OIIO::ImageSpec& spec) {
    ExrAttributes attributes;
    for (const OIIO::ParamValue& p : spec.extra_attribs)
        if (p.name().string().rfind("mrcs:", 0) == 0 && p.type() == OIIO::TypeDesc::STRING)
            attributes[p.name().string().substr(5)] = p.get_string();
    return attributes;
}

Channels read_channels(const std::string& path) {
    if (!fs::is_regular_file(path)) throw Error(path + ": cannot open file (no such file)");
    // OpenEXR's C++ reader allocates whatever a corrupt header claims (2 GB for a 207-byte file,
    // found by fuzzing); its core C library checks the header against the file first.
    static const bool exr_core = OIIO::attribute("openexr:core", 1);
    (void)exr_core;
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw Error(bounded_message(path + ": cannot read image: " + OIIO::geterror()));
    Channels c{in->spec(), {}};
    const OIIO::ImageSpec& spec = c.spec;
    if (spec.nchannels < 3)
        throw Error(path + ": expected an RGB image, found " + std::to_string(spec.nchannels) + " channel(s)");
    // A corrupt header can claim any size: refuse what memory cannot hold before allocating it.
    const std::string size = std::to_string(spec.width) + "x" + std::to_string(spec.height);
    if (spec.width <= 0 || spec.height <= 0) throw Error(path + ": the image has no pixels (" + size + ")");
    if (spec.depth != 1 || spec.deep)
        throw Error(path + ": expected a flat 2-D image, found a " + (spec.deep ? "deep" : "volume") + " one");
    const double pixels = static_cast<double>(spec.width) * spec.height;
    const double bytes = pixels * (static_cast<double>(spec.pixel_bytes(true)) + spec.nchannels * sizeof(float) + sizeof(Color));
    const double available = available_memory();
    if (available > 0.0 && bytes > available)
        throw Error(path + ": reading this " + size + " image of " + std::to_string(spec.nchannels) + " channels needs " +
                    format_bytes(bytes) + ", more than the " + format_bytes(available) + " of memory available");
    // A corrupt EXR header can claim millions of chunks in a file of a few hundred bytes, and
    // OpenEXR visits every one before it fails (a 1 x 2,000,000 image cut to 700 bytes: minutes; found
    // by fuzzing). Each chunk takes 16 bytes of the file at least.
    if (std::string(in->format_name()) == "openexr") {
        const double chunks = exr_chunks(spec), file_bytes = static_cast<double>(fs::file_size(path));
        if (16.0 * chunks > file_bytes)
            throw Error(path + ": its header claims a " + size + " image in " + std::to_string(static_cast<long long>(chunks)) +
                        " chunks, which need " + format_bytes(16.0 * chunks) + " of the file at least; the file has " +
                        format_bytes(file_bytes) + " (truncated or corrupt)");
    }
    // A TIFF is decoded a strip at a time into a buffer of RowsPerStrip rows, which a header may
    // set above the height (2^31 - 1 in a fuzzed file).
    if (const int rows = spec.get_int_attribute("tiff:RowsPerStrip", 0); rows > spec.height) {
        const double strip = static_cast<double>(rows) * spec.scanline_bytes(true);
        if (available > 0.0 && strip > available)
            throw Error(path + ": its TIFF strips of " + std::to_string(rows) + " rows (RowsPerStrip) in a " + size +
                        " image need " + format_bytes(strip) + ", more than the " + format_bytes(available) +
                        " of memory available");
    }
    // All of it at once in the file's own formats, converted here: OpenImageIO's read_image and
    // converting reads go in chunks of RowsPerStrip rows, whose loop overflows and never ends at
    // 2^31 - 1 and whose buffer is 25 GB there.
    std::vector<unsigned char> native(static_cast<size_t>(pixels) * spec.pixel_bytes(true));
    const OIIO::TypeDesc as_stored = OIIO::TypeDesc::UNKNOWN;
    const bool read =
        spec.tile_width > 0
            ? in->read_tiles(0, 0, spec.x, spec.x + spec.width, spec.y, spec.y + spec.height, spec.z, spec.z + 1, 0,
                             spec.nchannels, as_stored, native.data())
            : in->read_scanlines(0, 0, spec.y, spec.y + spec.height, spec.z, 0, spec.nchannels, as_stored, native.data());
    if (!read) throw Error(bounded_message(path + ": cannot read image: " + in->geterror()));
    c.data.resize(static_cast<size_t>(pixels) * spec.nchannels);
    const OIIO::stride_t pixel_bytes = static_cast<OIIO::stride_t>(spec.pixel_bytes(true));
    const OIIO::stride_t float_pixel = static_cast<OIIO::stride_t>(spec.nchannels * sizeof(float));
    size_t offset = 0;
    for (int k = 0; k < spec.nchannels; ++k) {
        const OIIO::TypeDesc format = spec.channelformat(k);
        if (!OIIO::convert_image(1, spec.width, spec.height, 1, native.data() + offset, format, pixel_bytes,
                                 pixel_bytes * spec.width, OIIO::AutoStride, c.data.data() + k, OIIO::TypeDesc::FLOAT,
                                 float_pixel, float_pixel * spec.width, OIIO::AutoStride))
            throw Error(path + ": cannot convert channel " + std::to_string(k) + " (" + format.c_str() + ") to float");
        offset += format.size();
    }
    return c;
}

}  // namespace

Image read_image(const std::string& path) { return read_channels(path).rgb(); }

Image read_radiance(const std::string& path) {
    const Channels c = read_channels(path);
    for (int k = 0; k < 3; ++k)
        if (!c.spec.channelformat(k).is_floating_point())
            throw Error(path + ": its pixels are " + c.spec.channelformat(k).c_str() +
                        " integers (display values, usually sRGB), not linear radiance: compare float images (EXR)");
    return c.rgb();
}

std::optional<Image> read_image_layer(const std::string& path, const std::string& layer) {
    const Channels c = read_channels(path);
    int index[3];
    for (int k = 0; k < 3; ++k) {
        const std::string name = layer + "." + "RGB"[k];
        const auto it = std::find(c.spec.channelnames.begin(), c.spec.channelnames.end(), name);
        if (it == c.spec.channelnames.end()) return std::nullopt;
        index[k] = static_cast<int>(it - c.spec.channelnames.begin());
    }
    return c.pick(index);
}

ImageLayers read_layers(const std::string& path) {
    const Channels c = read_channels(path);
    const std::vector<std::string>& names = c.spec.channelnames;
    const auto layer_of = [](const std::string& channel) {
        const size_t dot = channel.rfind('.');
        return dot == std::string::npos ? std::string() : channel.substr(0, dot);
    };
    const auto index_of = [&](const std::string& channel) {
        return static_cast<int>(std::find(names.begin(), names.end(), channel) - names.begin());
    };
    ImageLayers result{c.spec.width, c.spec.height, {}, mrcs_attributes(c.spec)};
    const size_t pixels = static_cast<size_t>(c.spec.width) * c.spec.height, n = names.size();
    const auto add = [&](const std::string& name, const std::vector<int>& index) {
        ImageLayer l{name, static_cast<int>(index.size()), std::vector<float>(pixels * index.size())};
        for (size_t p = 0; p < pixels; ++p)
            for (size_t k = 0; k < index.size(); ++k) l.data[p * index.size() + k] = c.data[p * n + index[k]];
        result.layers.push_back(std::move(l));
    };
    std::vector<char> taken(n, 0);
    for (size_t i = 0; i < n; ++i) {
        if (taken[i]) continue;
        const std::string layer = layer_of(names[i]), prefix = layer.empty() ? "" : layer + ".";
        std::vector<int> rgb;
        for (const char* channel : {"R", "G", "B"}) rgb.push_back(index_of(prefix + channel));
        const bool triplet = std::find(rgb.begin(), rgb.end(), static_cast<int>(i)) != rgb.end() &&
                             std::all_of(rgb.begin(), rgb.end(), [&](int k) { return k < static_cast<int>(n) && !taken[k]; });
        const bool alone = !layer.empty() && std::count_if(names.begin(), names.end(), [&](const std::string& name) {
                                                  return layer_of(name) == layer;
                                              }) == 1;
        if (!triplet) rgb = {static_cast<int>(i)};
        for (int k : rgb) taken[k] = 1;
        add(triplet ? (layer.empty() ? "RGB" : layer) : alone ? layer : names[i], rgb);
    }
    return result;
}

ExrAttributes read_exr_attributes(const std::string& path) {
    if (!fs::is_regular_file(path)) throw Error(path + ": cannot open file (no such file)");
    static const bool exr_core = OIIO::attribute("openexr:core", 1);  // as read_channels
    (void)exr_core;
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw Error(bounded_message(path + ": cannot read image: " + OIIO::geterror()));
    return mrcs_attributes(in->spec());
}

}  // namespace mrcs
