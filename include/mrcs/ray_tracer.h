// The only door to Embree: closest-hit and occlusion queries over a Scene's triangles.
// Nothing else in mrcs includes an Embree header.
#pragma once

#include "mrcs/scene.h"

#include <memory>

namespace mrcs {

struct Hit {
    bool valid = false;
    float t = 0.0f, u = 0.0f, v = 0.0f;
    uint32_t triangle = 0;
};

// A 16-wide shadow-ray packet, laid out exactly as Embree's RTCRay16 so it is traced in place.
// Fill org/dir/tnear/tfar for the active lanes and set valid[i] = -1 for them (0 = inactive).
// After occluded16, tfar[i] is -inf for every occluded active lane.
struct alignas(64) ShadowPacket16 {
    float org_x[16], org_y[16], org_z[16], tnear[16];
    float dir_x[16], dir_y[16], dir_z[16], time[16];
    float tfar[16];
    unsigned mask[16], id[16], flags[16];
    int valid[16];
};

// One shadow ray of a stream, laid out as Embree's RTCRay.
struct alignas(16) ShadowRay {
    float org_x, org_y, org_z, tnear;
    float dir_x, dir_y, dir_z, time;
    float tfar;
    unsigned mask, id, flags;
    bool occluded() const { return tfar < 0.0f; }
};

class RayTracer {
public:
    explicit RayTracer(const Scene& scene);
    ~RayTracer();
    RayTracer(const RayTracer&) = delete;
    RayTracer& operator=(const RayTracer&) = delete;

    const Scene& scene() const { return scene_; }
    // Offset for ray origins leaving a surface: relative to the scene's size.
    float epsilon() const { return epsilon_; }

    Hit intersect(const vec3& origin, const vec3& direction, float tmax = std::numeric_limits<float>::infinity()) const;
    bool occluded(const vec3& origin, const vec3& direction, float tmax) const;
    // Coherent packet of neighbouring rays (RTC_INTERSECT_CONTEXT_FLAG_COHERENT).
    void occluded16(ShadowPacket16& packet) const;
    // Incoherent stream (rtcOccluded1M); each ray's tfar becomes -inf where occluded.
    void occluded_stream(ShadowRay* rays, size_t count) const;

    // Origin offset from a surface point along its normal, to the side direction leaves towards.
    vec3 offset_origin(const vec3& p, const vec3& normal, const vec3& direction) const {
        return p + (glm::dot(normal, direction) >= 0.0f ? epsilon_ : -epsilon_) * normal;
    }

    // The shadow ray from surface point p (geometric normal ng) to target: it leaves from the
    // offset origin and stops 1e-4 of the remaining distance short of the target, so neither
    // end's own surface occludes it.
    struct Segment {
        vec3 origin, direction;
        float tfar;
    };
    Segment segment_to(const vec3& p, const vec3& ng, const vec3& target) const {
        const vec3 origin = offset_origin(p, ng, target - p);
        const vec3 w = target - origin;
        const float d = glm::length(w);
        return {origin, w / d, d * (1.0f - 1e-4f)};
    }

private:
    struct Impl;
    const Scene& scene_;
    std::unique_ptr<Impl> impl_;
    float epsilon_ = 1e-4f;
};

// Fills packet lane i (and marks it active) with a shadow ray.
inline void set_lane(ShadowPacket16& p, int i, const vec3& origin, const vec3& dir, float tfar) {
    p.org_x[i] = origin.x; p.org_y[i] = origin.y; p.org_z[i] = origin.z; p.tnear[i] = 0.0f;
    p.dir_x[i] = dir.x; p.dir_y[i] = dir.y; p.dir_z[i] = dir.z; p.time[i] = 0.0f;
    p.tfar[i] = tfar; p.mask[i] = ~0u; p.id[i] = static_cast<unsigned>(i); p.flags[i] = 0;
    p.valid[i] = -1;
}

inline ShadowRay make_shadow_ray(const vec3& origin, const vec3& dir, float tfar) {
    return ShadowRay{origin.x, origin.y, origin.z, 0.0f, dir.x, dir.y, dir.z, 0.0f, tfar, ~0u, 0u, 0u};
}

}  // namespace mrcs
