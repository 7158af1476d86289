// The only door to Embree: closest-hit and occlusion queries over a Scene's triangles.
// Nothing else in mrcs includes an Embree header.
#pragma once

#include "mrcs/scene.h"

#include <cstring>
#include <limits>
#include <memory>
#include <string>

namespace mrcs {

struct Hit {
    bool valid = false;
    float t = 0.0f, u = 0.0f, v = 0.0f;
    uint32_t triangle = 0;
};

// Which Embree kernels trace the rays: a device configuration and a packet width.
struct EmbreeOptions {
    std::string config;    // passed to rtcNewDevice, e.g. "isa=avx2" or "isa=sse4.2"; empty: the CPU's best
    int packet_width = 0;  // 4, 8 or 16 lanes per Embree call; 0: the device's native width

    // MRCS_EMBREE_CONFIG and MRCS_PACKET_WIDTH from the environment (unset: the defaults above).
    static EmbreeOptions from_environment();
};

// What a device turned out to be: reports carry it, since it decides which kernels ran.
struct EmbreeInfo {
    std::string version;   // e.g. "3.13.5"
    std::string config;    // as passed to rtcNewDevice
    int native_width = 4;  // the widest packet the device traces without its stream filter
    int packet_width = 4;  // the width packets are traced at
};

// What one Embree device reports for these options, without a scene. Throws Error when the
// device cannot be made (an ISA the CPU lacks, a bad config) or the packet width is not 4, 8, 16.
EmbreeInfo probe_embree(const EmbreeOptions& options);

// Where every occlusion query starts along its ray: a shadow ray's direction is its whole segment
// (RayTracer::segment_to), so it skips the first 1e-4 of the way as it stops 1e-4 short of the
// target. A gather point on the crease of two walls lies on the other wall's plane, whose hit at
// t ~ 0 would shadow it from every light; which points land there depends on the ISA.
constexpr float kShadowRayStart = 1e-4f;

// Sixteen shadow rays traced as one coherent bundle (a 4x4 block of pixels), stored as 16/W
// Embree packets of W lanes each (RTCRay4, RTCRay8 or RTCRay16 back to back), W the tracer's
// packet width, so each part is traced in place at the width the CPU runs natively.
// Every lane always holds a valid ray, and in a part with an active lane every inactive lane is a
// dead one (tfar = -inf), since a packet wider than the native width goes through Embree's
// stream filter, which ignores `valid`; a part with no active lane is not traced at all.
// After RayTracer::occluded, an active lane's tfar is -inf where the ray is occluded.
class ShadowPacket {
public:
    static constexpr int kLanes = 16;
    // Every lane starts dead; the fields no ray changes (tnear, time, mask, id, flags) are written
    // here once, so set() and kill() write only origin, direction and tfar.
    explicit ShadowPacket(int width = kLanes);

    int width() const { return width_; }
    void set(int lane, const vec3& origin, const vec3& dir, float tfar);
    // An inactive lane: a dead ray (origin 0, direction +Z, tfar -inf).
    void kill(int lane);
    bool active(int lane) const { return valid_[lane] != 0; }
    bool occluded(int lane) const { return field(lane, kTfar) < 0.0f; }

    // Every lane at once, in lane order (structure of arrays): what a lane-parallel set-up writes.
    // valid: -1 for a ray to trace, 0 for a dead one (origin 0, direction +Z, tfar -inf).
    struct Lanes {
        alignas(64) float origin[3][kLanes], direction[3][kLanes], tfar[kLanes];
        alignas(64) int valid[kLanes];
    };
    void set(const Lanes& lanes);
    // Every lane inactive, its ray left as it was (a valid one: the constructor's dead ray, or an
    // earlier one): occluded() then hands Embree nothing.
    void deactivate_all();
    // Per lane, -1 where its ray was traced and not occluded, else 0.
    void unoccluded(int mask[kLanes]) const;

private:
    friend class RayTracer;
    // The twelve fields of an RTCRayN, each N floats (or unsigned ints) wide.
    enum Field { kOrgX, kOrgY, kOrgZ, kTnear, kDirX, kDirY, kDirZ, kTime, kTfar, kMask, kId, kFlags, kFields };
    int index(int lane, Field f) const { return (((lane >> shift_) * kFields + f) << shift_) + (lane & (width_ - 1)); }
    float& field(int lane, Field f) { return data_[index(lane, f)]; }
    float field(int lane, Field f) const { return data_[index(lane, f)]; }
    void set_bits(int lane, Field f, unsigned bits) { std::memcpy(&field(lane, f), &bits, sizeof bits); }
    template <int W>
    void set_parts(const Lanes& lanes);
    template <int W>
    void unoccluded_parts(int mask[kLanes]) const;

    alignas(64) float data_[kFields * kLanes];
    alignas(64) int valid_[kLanes];
    int width_, shift_;  // width_ = 1 << shift_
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
    explicit RayTracer(const Scene& scene, const EmbreeOptions& embree = EmbreeOptions::from_environment());
    ~RayTracer();
    RayTracer(const RayTracer&) = delete;
    RayTracer& operator=(const RayTracer&) = delete;

    const Scene& scene() const { return scene_; }
    // Offset for ray origins leaving a surface: relative to the scene's size.
    float epsilon() const { return epsilon_; }

    Hit intersect(const vec3& origin, const vec3& direction, float tmax = std::numeric_limits<float>::infinity()) const;
    bool occluded(const vec3& origin, const vec3& direction, float tmax) const;
    // Coherent packets of neighbouring rays (RTC_INTERSECT_CONTEXT_FLAG_COHERENT), each part of
    // `packet` that has an active lane traced as one Embree call.
    void occluded(ShadowPacket& packet) const;
    // The device, its kernels and the width packets are traced at; a ShadowPacket for this
    // tracer is made as ShadowPacket(packet_width()).
    const EmbreeInfo& embree() const { return embree_; }
    int packet_width() const { return embree_.packet_width; }
    // Incoherent stream (rtcOccluded1M); each ray's tfar becomes -inf where occluded. Every
    // occlusion query starts at t = kShadowRayStart.
    void occluded_stream(ShadowRay* rays, size_t count) const;

    // Origin offset from a surface point along its normal, to the side direction leaves towards.
    vec3 offset_origin(const vec3& p, const vec3& normal, const vec3& direction) const {
        return offset_origin(p, normal, direction, epsilon_);
    }
    static vec3 offset_origin(const vec3& p, const vec3& normal, const vec3& direction, float epsilon) {
        return p + (glm::dot(normal, direction) >= 0.0f ? epsilon : -epsilon) * normal;
    }

    // The shadow ray from surface point p (geometric normal ng) to target: it leaves from the
    // offset origin and stops 1e-4 of the remaining distance short of the target, so neither
    // end's own surface occludes it (and it starts at kShadowRayStart of the way, so that neither
    // does a surface the origin touches, at a crease). The direction is the whole way there, not a unit vector
    // (Embree takes either): t runs over [0, 1 - 1e-4], with no square root or division, which
    // were most of the cost of setting up a shadow ray.
    struct Segment {
        vec3 origin, direction;
        float tfar;
    };
    Segment segment_to(const vec3& p, const vec3& ng, const vec3& target) const {
        return segment_to(p, ng, target, epsilon_);
    }
    static Segment segment_to(const vec3& p, const vec3& ng, const vec3& target, float epsilon) {
        const vec3 origin = offset_origin(p, ng, target - p, epsilon);
        return {origin, target - origin, 1.0f - 1e-4f};
    }

private:
    struct Impl;
    const Scene& scene_;
    std::unique_ptr<Impl> impl_;
    EmbreeInfo embree_;
    float epsilon_ = 1e-4f;
};

inline ShadowPacket::ShadowPacket(int width) : width_(width), shift_(width == 4 ? 2 : width == 8 ? 3 : 4) {
    for (int lane = 0; lane < kLanes; ++lane) {
        field(lane, kTnear) = kShadowRayStart;
        field(lane, kTime) = 0.0f;
        set_bits(lane, kMask, ~0u);
        set_bits(lane, kId, static_cast<unsigned>(lane));
        set_bits(lane, kFlags, 0u);
        kill(lane);
    }
}

inline void ShadowPacket::set(int lane, const vec3& origin, const vec3& dir, float tfar) {
    field(lane, kOrgX) = origin.x; field(lane, kOrgY) = origin.y; field(lane, kOrgZ) = origin.z;
    field(lane, kDirX) = dir.x; field(lane, kDirY) = dir.y; field(lane, kDirZ) = dir.z;
    field(lane, kTfar) = tfar;
    valid_[lane] = -1;
}

inline void ShadowPacket::kill(int lane) {
    set(lane, vec3(0.0f), vec3(0.0f, 0.0f, 1.0f), -std::numeric_limits<float>::infinity());
    valid_[lane] = 0;
}

inline void ShadowPacket::set(const Lanes& lanes) {
    // A width known at compile time: the copies become a few vector moves, not calls to memcpy.
    if (width_ == 4) set_parts<4>(lanes);
    else if (width_ == 8) set_parts<8>(lanes);
    else set_parts<16>(lanes);
}

template <int W>
void ShadowPacket::set_parts(const Lanes& lanes) {
    // Each Embree packet of the parts holds W consecutive lanes of every field.
    for (int first = 0; first < kLanes; first += W) {
        for (int c = 0; c < 3; ++c) {
            std::memcpy(&field(first, static_cast<Field>(kOrgX + c)), &lanes.origin[c][first], sizeof(float) * W);
            std::memcpy(&field(first, static_cast<Field>(kDirX + c)), &lanes.direction[c][first], sizeof(float) * W);
        }
        std::memcpy(&field(first, kTfar), &lanes.tfar[first], sizeof(float) * W);
    }
    std::memcpy(valid_, lanes.valid, sizeof valid_);
}

inline void ShadowPacket::deactivate_all() { std::memset(valid_, 0, sizeof valid_); }

inline void ShadowPacket::unoccluded(int mask[kLanes]) const {
    if (width_ == 4) unoccluded_parts<4>(mask);
    else if (width_ == 8) unoccluded_parts<8>(mask);
    else unoccluded_parts<16>(mask);
}

template <int W>
void ShadowPacket::unoccluded_parts(int mask[kLanes]) const {
    for (int first = 0; first < kLanes; first += W) {
        const float* tfar = data_ + index(first, kTfar);
        for (int l = 0; l < W; ++l) mask[first + l] = valid_[first + l] & -static_cast<int>(!(tfar[l] < 0.0f));
    }
}

inline ShadowRay make_shadow_ray(const vec3& origin, const vec3& dir, float tfar) {
    return ShadowRay{origin.x, origin.y, origin.z, kShadowRayStart, dir.x, dir.y, dir.z, 0.0f, tfar, ~0u, 0u, 0u};
}

}  // namespace mrcs
