// glTF 2.0 (.gltf, embedded or .glb) to Scene, through tinygltf.
#pragma once

#include "mrcs/scene.h"

#include <string>
#include <vector>

namespace mrcs {

// Loads every triangle primitive of the default scene with composed node transforms, materials,
// emissive area lights, KHR_lights_punctual (point, spot and directional) and cameras. A scene
// without lights loads (a sky may light it; the pipeline checks). Throws Error with one line
// "PATH: what is wrong" on any bad input; non-fatal oddities go to warnings.
Scene load_gltf(const std::string& path, std::vector<std::string>* warnings = nullptr);

}  // namespace mrcs
