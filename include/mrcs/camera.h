// A scene camera over an image of given size: primary rays and the projection back to pixels.
#pragma once

#include "mrcs/flag_checks.h"
#include "mrcs/scene.h"

#include <optional>
#include <string>

namespace mrcs {

class ImageCamera {
public:
    ImageCamera(const Camera& camera, int width, int height);
    int width() const { return width_; }
    int height() const { return height_; }
    // Where the primary ray through image position (x, y) starts, in pixels with (0,0) the top-left
    // corner: the eye of a perspective camera, the image plane of an orthographic one.
    vec3 origin(float x, float y) const;
    // That ray's unit direction (the camera's axis for every pixel of an orthographic camera).
    vec3 direction(float x, float y) const;
    // Image position of a world point, if it lies in front of the camera.
    std::optional<vec2> project(const vec3& p) const;
    // Where the unit direction d (towards infinity, e.g. towards a sun) shows on the image: its
    // projected point if that lies inside the image, else where the line from the image centre
    // towards it (or, behind the camera, towards the side it leans to) meets the border.
    vec2 direction_marker(const vec3& d) const;

private:
    // The image-plane offset of (x, y) at unit distance (perspective) or in world units (orthographic).
    vec2 screen(float x, float y) const;

    int width_, height_;
    bool orthographic_;
    vec3 origin_, right_, up_, forward_;
    float half_height_, aspect_;  // half_height_: tan(yfov / 2), or ymag
};

// The camera glTF viewers make for a scene without one: looking along -Z at the centre of the
// bounding box, far enough that the bounding sphere fits a vertical field of view of 0.8 rad.
Camera framing_camera(const Bounds& bounds);

// A camera given as text: "eye=X,Y,Z;target=X,Y,Z;up=X,Y,Z;fov=DEG" in any order, up (default 0,1,0)
// and fov (vertical, degrees, default 45) optional; a perspective camera at eye looking at target.
// A text without '=' is no look-at (an index or a name): nullopt. A malformed one throws Error.
std::optional<Camera> parse_look_at(const std::string& text);
// --camera's check: an index or a name passes (the scene is not known yet), a look-at must parse.
FlagCheck camera_check();

// The scene camera a --camera value other than a look-at names: a 0-based index in the order of the
// scene's camera nodes, or a camera's name. Errors start with `path` and list the scene's cameras.
const Camera& select_camera(const Scene& scene, const std::string& index_or_name, const std::string& path);

}  // namespace mrcs
