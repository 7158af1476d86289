#include "mrcs/ray_tracer.h"

#include <embree3/rtcore.h>

#include <cstddef>

namespace mrcs {

static_assert(sizeof(ShadowRay) == sizeof(RTCRay) && offsetof(ShadowRay, tfar) == offsetof(RTCRay, tfar) &&
                  offsetof(ShadowRay, flags) == offsetof(RTCRay, flags),
              "ShadowRay must match RTCRay");
static_assert(offsetof(ShadowPacket16, tfar) == offsetof(RTCRay16, tfar) &&
                  offsetof(ShadowPacket16, flags) == offsetof(RTCRay16, flags) &&
                  offsetof(ShadowPacket16, valid) == sizeof(RTCRay16),
              "ShadowPacket16 must start with an RTCRay16");

struct RayTracer::Impl {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    ~Impl() {
        if (scene) rtcReleaseScene(scene);
        if (device) rtcReleaseDevice(device);
    }
};

namespace {

RTCRay make_ray(const vec3& origin, const vec3& direction, float tmax) {
    RTCRay ray;
    ray.org_x = origin.x; ray.org_y = origin.y; ray.org_z = origin.z; ray.tnear = 0.0f;
    ray.dir_x = direction.x; ray.dir_y = direction.y; ray.dir_z = direction.z; ray.time = 0.0f;
    ray.tfar = tmax; ray.mask = ~0u; ray.id = 0; ray.flags = 0;
    return ray;
}

void check_device(RTCDevice device) {
    RTCError e = rtcGetDeviceError(device);
    if (e != RTC_ERROR_NONE) throw Error("embree: error " + std::to_string(static_cast<int>(e)));
}

}  // namespace

RayTracer::RayTracer(const Scene& scene) : scene_(scene), impl_(std::make_unique<Impl>()) {
    impl_->device = rtcNewDevice("verbose=0");
    if (!impl_->device) throw Error("embree: cannot create a device");
    impl_->scene = rtcNewScene(impl_->device);
    rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);

    RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), scene.positions.size()));
    for (size_t i = 0; i < scene.positions.size(); ++i) {
        vertices[3 * i + 0] = scene.positions[i].x;
        vertices[3 * i + 1] = scene.positions[i].y;
        vertices[3 * i + 2] = scene.positions[i].z;
    }
    auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), scene.triangles.size()));
    for (size_t t = 0; t < scene.triangles.size(); ++t) {
        indices[3 * t + 0] = scene.triangles[t].x;
        indices[3 * t + 1] = scene.triangles[t].y;
        indices[3 * t + 2] = scene.triangles[t].z;
    }
    rtcCommitGeometry(geom);
    rtcAttachGeometry(impl_->scene, geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(impl_->scene);
    check_device(impl_->device);

    const Bounds b = scene.bounds();
    const float extent = glm::max(b.diagonal(), glm::max(glm::length(b.lower), glm::length(b.upper)));
    epsilon_ = 1e-4f * glm::max(extent, 1e-3f);
}

RayTracer::~RayTracer() = default;

Hit RayTracer::intersect(const vec3& origin, const vec3& direction, float tmax) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh;
    rh.ray = make_ray(origin, direction, tmax);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(impl_->scene, &context, &rh);
    Hit hit;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
    hit.valid = true;
    hit.t = rh.ray.tfar;
    hit.u = rh.hit.u;
    hit.v = rh.hit.v;
    hit.triangle = rh.hit.primID;
    return hit;
}

bool RayTracer::occluded(const vec3& origin, const vec3& direction, float tmax) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRay ray = make_ray(origin, direction, tmax);
    rtcOccluded1(impl_->scene, &context, &ray);
    return ray.tfar < 0.0f;
}

void RayTracer::occluded16(ShadowPacket16& packet) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcOccluded16(packet.valid, impl_->scene, &context, reinterpret_cast<RTCRay16*>(&packet));
}

void RayTracer::occluded_stream(ShadowRay* rays, size_t count) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    rtcOccluded1M(impl_->scene, &context, reinterpret_cast<RTCRay*>(rays), static_cast<unsigned>(count),
                  sizeof(ShadowRay));
}

}  // namespace mrcs
