// The VPL overlay: every VPL projected over the preview, even when occluded, coloured by level;
// suns (glTF and sky) as diamonds where their direction meets the image, or its border; MRCS
// representatives (LightSlice: one slice's) ringed; LightSlice's slices tinted a colour each.
#pragma once

#include "mrcs/camera.h"
#include "mrcs/image.h"
#include "mrcs/vpl.h"

#include <vector>

namespace mrcs {

// Colour of a level in the overlay (0 yellow, 1 cyan, 2 magenta, 3+ orange).
glm::u8vec3 level_colour(int level);

// A colour per region (LightSlice's slices), bright enough to tint any preview.
glm::u8vec3 region_colour(uint32_t region);

// The method extras (MethodResult::extras) the overlay draws: the VPLs it rings
// (std::vector<uint32_t>) and a region per pixel (std::vector<int32_t>).
constexpr const char* kMarkedExtra = "marked";
constexpr const char* kRegionsExtra = "regions";

// `regions`, when given, holds a region per pixel (-1: none): each pixel is tinted half-way to its
// region's colour under the VPL markers.
std::vector<uint8_t> draw_vpl_overlay(const Image& image, float exposure, const ImageCamera& camera,
                                      const std::vector<Vpl>& vpls, const std::vector<uint32_t>& representatives = {},
                                      const std::vector<int32_t>& regions = {});

}  // namespace mrcs
