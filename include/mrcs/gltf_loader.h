// glTF 2.0 (.gltf, embedded or .glb) to Scene, through tinygltf.
#pragma once

#include "mrcs/scene.h"

#include <optional>
#include <string>
#include <vector>

namespace mrcs {

// Loads every triangle primitive of the default scene with composed node transforms, materials,
// emissive area lights, KHR_lights_punctual (point, spot and directional) and cameras. A scene
// without lights loads (a sky may light it; the pipeline checks). Throws Error with one line
// "PATH: what is wrong" on any bad input; non-fatal oddities go to warnings.
Scene load_gltf(const std::string& path, std::vector<std::string>* warnings = nullptr);

// The default scene's extras.image_size, read from the file's JSON alone (no buffer, image or
// mesh is read), so that a run can be checked at its size before it is loaded; none where the
// file does not give one (or cannot be read: its load then says why).
std::optional<glm::ivec2> gltf_image_size(const std::string& path);

}  // namespace mrcs
