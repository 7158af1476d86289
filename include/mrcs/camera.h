// A pinhole camera over an image of given size: primary rays and the projection back to pixels.
#pragma once

#include "mrcs/scene.h"

#include <optional>

namespace mrcs {

class PinholeCamera {
public:
    PinholeCamera(const Camera& camera, int width, int height);
    int width() const { return width_; }
    int height() const { return height_; }
    vec3 origin() const { return origin_; }
    // Unit direction through image position (x, y) in pixels, (0,0) the top-left corner.
    vec3 direction(float x, float y) const;
    // Image position of a world point, if it lies in front of the camera.
    std::optional<vec2> project(const vec3& p) const;

private:
    int width_, height_;
    vec3 origin_, right_, up_, forward_;
    float tan_half_y_, aspect_;
};

}  // namespace mrcs
