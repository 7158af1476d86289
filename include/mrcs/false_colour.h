// PNG maps of a non-negative quantity per pixel (an error, a cut size) in false colour, with a
// scale bar that says what the colours mean.
#pragma once

#include "mrcs/image.h"

#include <cstdint>
#include <string>
#include <vector>

namespace mrcs {

// The 99th percentile of the per-pixel values (each pixel's sum of channels, the finite ones), or
// their largest when that is 0: the top of an error map's scale, which a few outliers would
// otherwise push up until the rest is black.
double percentile_99(const Image& values);

// 8-bit RGB pixels of the per-pixel values (sum of channels) in a perceptually ordered map: black
// at 0 up to yellow-white at `top`; values above it, and non-finite ones, at the top.
std::vector<uint8_t> false_colour(const Image& values, double top);

// Writes (atomically) the PNG of `values` in false colour from 0 to `top`, with a scale bar under
// it: the map's colours from 0 at its left end to `top` at its right, each end labelled with its
// number (an integer as such, else three significant digits). At least 24 pixels wide: the
// map is padded with black on the right when the labels need it.
void write_false_colour_map(const std::string& path, const Image& values, double top);

// The rows write_false_colour_map adds under the map (the bar, then its labels).
constexpr int kScaleBarRows = 8, kScaleLabelRows = 7;

}  // namespace mrcs
