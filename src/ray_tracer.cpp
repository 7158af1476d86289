#include "mrcs/ray_tracer.h"

#include <embree3/rtcore.h>

#include <array>
#include <cstddef>
#include <cstdlib>

namespace mrcs {

static_assert(sizeof(ShadowRay) == sizeof(RTCRay) && offsetof(ShadowRay, tfar) == offsetof(RTCRay, tfar) &&
                  offsetof(ShadowRay, flags) == offsetof(RTCRay, flags),
              "ShadowRay must match RTCRay");
// A ShadowPacket's parts are RTCRay4, RTCRay8 or RTCRay16: twelve fields of W 4-byte lanes each.
static_assert(sizeof(RTCRay4) == 12 * 4 * 4 && sizeof(RTCRay8) == 12 * 8 * 4 && sizeof(RTCRay16) == 12 * 16 * 4 &&
                  offsetof(RTCRay8, tfar) == 8 * 8 * 4 && offsetof(RTCRay16, flags) == 11 * 16 * 4,
              "ShadowPacket must be laid out as Embree's ray packets");

// Opaque triangles and alpha-tested ones are separate Embree geometries, so that only the latter
// pay for a filter function. Each maps its primitives back to the scene's triangles.
struct TriangleGeometry {
    const Scene* scene = nullptr;
    std::vector<uint32_t> triangles;
};
constexpr unsigned kOpaqueGeometry = 0, kAlphaTestedGeometry = 1;

struct RayTracer::Impl {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::array<TriangleGeometry, 2> geometries;  // by Embree geometry ID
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

const char* error_name(RTCError e) {
    switch (e) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "the CPU does not support that ISA";
    case RTC_ERROR_CANCELLED: return "cancelled";
    default: return "unknown error";
    }
}

void check_device(RTCDevice device) {
    RTCError e = rtcGetDeviceError(device);
    if (e != RTC_ERROR_NONE) throw Error(std::string("embree: ") + error_name(e));
}

// A device for the options, with what it is; throws a message naming the config when Embree
// refuses it.
RTCDevice new_device(const EmbreeOptions& options, EmbreeInfo& info) {
    const int width = options.packet_width;
    if (width != 0 && width != 4 && width != 8 && width != 16)
        throw Error("MRCS_PACKET_WIDTH: " + std::to_string(width) + " is not 4, 8 or 16");
    RTCDevice device = rtcNewDevice(options.config.c_str());
    if (!device)
        throw Error("embree: cannot create a device with MRCS_EMBREE_CONFIG=\"" + options.config +
                    "\": " + error_name(rtcGetDeviceError(nullptr)));
    info.config = options.config;
    info.version = std::to_string(rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_VERSION_MAJOR)) + "." +
                   std::to_string(rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_VERSION_MINOR)) + "." +
                   std::to_string(rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_VERSION_PATCH));
    info.native_width = rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED)  ? 16
                        : rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED) ? 8
                                                                                                 : 4;
    info.packet_width = width != 0 ? width : info.native_width;
    return device;
}

// Embree filter of the alpha-tested geometry: a hit in a hole of the alpha mask is rejected, so
// camera, VPL, shadow and path rays all go on through it.
void reject_hits_in_holes(const RTCFilterFunctionNArguments* args) {
    const auto* geometry = static_cast<const TriangleGeometry*>(args->geometryUserPtr);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] == 0) continue;
        const uint32_t t = geometry->triangles[RTCHitN_primID(args->hit, args->N, i)];
        if (geometry->scene->cut_out(t, RTCHitN_u(args->hit, args->N, i), RTCHitN_v(args->hit, args->N, i)))
            args->valid[i] = 0;
    }
}

void attach_triangles(RTCDevice device, RTCScene scene, const TriangleGeometry& g, unsigned id) {
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    const std::vector<vec3>& positions = g.scene->positions;
    auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), positions.size()));
    for (size_t i = 0; i < positions.size(); ++i) {
        vertices[3 * i + 0] = positions[i].x;
        vertices[3 * i + 1] = positions[i].y;
        vertices[3 * i + 2] = positions[i].z;
    }
    auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), g.triangles.size()));
    for (size_t k = 0; k < g.triangles.size(); ++k) {
        const glm::uvec3& t = g.scene->triangles[g.triangles[k]];
        indices[3 * k + 0] = t.x;
        indices[3 * k + 1] = t.y;
        indices[3 * k + 2] = t.z;
    }
    if (id == kAlphaTestedGeometry) {
        rtcSetGeometryUserData(geom, const_cast<TriangleGeometry*>(&g));
        rtcSetGeometryIntersectFilterFunction(geom, reject_hits_in_holes);
        rtcSetGeometryOccludedFilterFunction(geom, reject_hits_in_holes);
    }
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(scene, geom, id);
    rtcReleaseGeometry(geom);
}

// An environment variable's value, empty when unset.
std::string environment(const char* name) {
    const char* value = std::getenv(name);
    return value ? value : "";
}

}  // namespace

EmbreeOptions EmbreeOptions::from_environment() {
    EmbreeOptions options;
    options.config = environment("MRCS_EMBREE_CONFIG");
    const std::string width = environment("MRCS_PACKET_WIDTH");
    if (!width.empty()) {
        if (width != "4" && width != "8" && width != "16")
            throw Error("MRCS_PACKET_WIDTH: \"" + width + "\" is not 4, 8 or 16");
        options.packet_width = std::stoi(width);
    }
    return options;
}

EmbreeInfo probe_embree(const EmbreeOptions& options) {
    EmbreeInfo info;
    rtcReleaseDevice(new_device(options, info));
    return info;
}

RayTracer::RayTracer(const Scene& scene, const EmbreeOptions& embree) : scene_(scene), impl_(std::make_unique<Impl>()) {
    impl_->device = new_device(embree, embree_);
    impl_->scene = rtcNewScene(impl_->device);
    rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
    // Watertight: without the robust mode a ray through the shared edge of two triangles slips
    // between them on every ISA (a camera ray finds nothing, a shadow ray leaves a closed room).
    rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);

    for (TriangleGeometry& g : impl_->geometries) g.scene = &scene;
    for (uint32_t t = 0; t < scene.triangles.size(); ++t)
        impl_->geometries[scene.alpha_tested(t) ? kAlphaTestedGeometry : kOpaqueGeometry].triangles.push_back(t);
    if (!impl_->geometries[kAlphaTestedGeometry].triangles.empty() &&
        !rtcGetDeviceProperty(impl_->device, RTC_DEVICE_PROPERTY_FILTER_FUNCTION_SUPPORTED))
        throw Error("embree: this Embree build has no filter functions, which alpha-masked materials need");
    for (unsigned id : {kOpaqueGeometry, kAlphaTestedGeometry})
        if (!impl_->geometries[id].triangles.empty())
            attach_triangles(impl_->device, impl_->scene, impl_->geometries[id], id);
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
    hit.triangle = impl_->geometries[rh.hit.geomID].triangles[rh.hit.primID];
    return hit;
}

bool RayTracer::occluded(const vec3& origin, const vec3& direction, float tmax) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRay ray = make_ray(origin, direction, tmax);
    ray.tnear = kShadowRayStart;
    rtcOccluded1(impl_->scene, &context, &ray);
    return ray.tfar < 0.0f;
}

void RayTracer::occluded(ShadowPacket& packet) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    const int w = packet.width();
    for (int first = 0; first < ShadowPacket::kLanes; first += w) {
        bool any = false;
        for (int l = first; l < first + w; ++l) any |= packet.active(l);
        if (!any) continue;
        const int* valid = packet.valid_ + first;
        float* rays = &packet.field(first, ShadowPacket::kOrgX);
        if (w == 16) rtcOccluded16(valid, impl_->scene, &context, reinterpret_cast<RTCRay16*>(rays));
        else if (w == 8) rtcOccluded8(valid, impl_->scene, &context, reinterpret_cast<RTCRay8*>(rays));
        else rtcOccluded4(valid, impl_->scene, &context, reinterpret_cast<RTCRay4*>(rays));
    }
}

void RayTracer::occluded_stream(ShadowRay* rays, size_t count) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    rtcOccluded1M(impl_->scene, &context, reinterpret_cast<RTCRay*>(rays), static_cast<unsigned>(count),
                  sizeof(ShadowRay));
}

}  // namespace mrcs
