#include "render/embree_scene.h"

#include <embree3/rtcore.h>

#include <cmath>
#include <limits>
#include <mutex>
#include <string>

#include "core/error.h"

namespace rime::render {

namespace {

const char* errorName(RTCError code) {
    switch (code) {
        case RTC_ERROR_NONE: return "RTC_ERROR_NONE";
        case RTC_ERROR_UNKNOWN: return "RTC_ERROR_UNKNOWN";
        case RTC_ERROR_INVALID_ARGUMENT: return "RTC_ERROR_INVALID_ARGUMENT";
        case RTC_ERROR_INVALID_OPERATION: return "RTC_ERROR_INVALID_OPERATION";
        case RTC_ERROR_OUT_OF_MEMORY: return "RTC_ERROR_OUT_OF_MEMORY";
        case RTC_ERROR_UNSUPPORTED_CPU: return "RTC_ERROR_UNSUPPORTED_CPU";
        case RTC_ERROR_CANCELLED: return "RTC_ERROR_CANCELLED";
    }
    return "unknown Embree error";
}

}  // namespace

struct EmbreeScene::Impl {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    bool committed = false;
    // Embree calls the error callback from inside its own (C) code, possibly on worker
    // threads; throwing through it is undefined, so the callback records the first error
    // and the calling API function rethrows it.
    std::mutex errorMutex;
    std::string pendingError;

    static void onError(void* user, RTCError code, const char* text) {
        auto* self = static_cast<Impl*>(user);
        std::lock_guard<std::mutex> lock(self->errorMutex);
        if (self->pendingError.empty())
            self->pendingError = std::string("Embree: ") + errorName(code) + ": " +
                                 (text ? text : "");
    }

    void check(const char* what) {
        std::string message;
        {
            std::lock_guard<std::mutex> lock(errorMutex);
            message.swap(pendingError);
        }
        if (!message.empty()) throw Error(std::string(what) + ": " + message);
    }

    ~Impl() {
        if (scene) rtcReleaseScene(scene);
        if (device) rtcReleaseDevice(device);
    }
};

EmbreeScene::EmbreeScene(const std::string& deviceConfig) : mImpl(std::make_unique<Impl>()) {
    mImpl->device = rtcNewDevice(deviceConfig.empty() ? nullptr : deviceConfig.c_str());
    if (!mImpl->device) {
        const RTCError code = rtcGetDeviceError(nullptr);
        throw Error(std::string("Embree: cannot create device with config \"") + deviceConfig +
                    "\": " + errorName(code));
    }
    rtcSetDeviceErrorFunction(mImpl->device, &Impl::onError, mImpl.get());
    mImpl->scene = rtcNewScene(mImpl->device);
    mImpl->check("rtcNewScene");
    rtcSetSceneFlags(mImpl->scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(mImpl->scene, RTC_BUILD_QUALITY_MEDIUM);
    mImpl->check("scene setup");
}

EmbreeScene::~EmbreeScene() = default;

uint32_t EmbreeScene::addTriangleMesh(const std::vector<Vec3d>& positions,
                                      const std::vector<uint32_t>& indices) {
    if (mImpl->committed) throw Error("EmbreeScene: geometry added after commit()");
    if (indices.size() % 3 != 0) throw InputError("triangle mesh: index count not a multiple of 3");
    for (uint32_t i : indices)
        if (i >= positions.size()) throw InputError("triangle mesh: vertex index out of range");
    RTCGeometry geom = rtcNewGeometry(mImpl->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    mImpl->check("rtcNewGeometry(triangle)");
    // Embree reads vertices with 16-byte loads, so the buffer it allocates is padded.
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), positions.size()));
    auto* f = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0,
                                                             RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                                             indices.size() / 3));
    if (!v || !f) {
        rtcReleaseGeometry(geom);
        mImpl->check("rtcSetNewGeometryBuffer");
        throw Error("Embree: cannot allocate triangle buffers");
    }
    for (std::size_t i = 0; i < positions.size(); ++i) {
        v[3 * i + 0] = static_cast<float>(positions[i].x);
        v[3 * i + 1] = static_cast<float>(positions[i].y);
        v[3 * i + 2] = static_cast<float>(positions[i].z);
    }
    for (std::size_t i = 0; i < indices.size(); ++i) f[i] = indices[i];
    rtcCommitGeometry(geom);
    const uint32_t id = rtcAttachGeometry(mImpl->scene, geom);
    rtcReleaseGeometry(geom);
    mImpl->check("triangle mesh");
    return id;
}

uint32_t EmbreeScene::addSpheres(const std::vector<Vec3d>& centres,
                                 const std::vector<double>& radii) {
    if (mImpl->committed) throw Error("EmbreeScene: geometry added after commit()");
    if (centres.size() != radii.size()) throw InputError("spheres: centre/radius count mismatch");
    for (double r : radii)
        if (!(r > 0) || !std::isfinite(r)) throw InputError("spheres: radius must be positive");
    RTCGeometry geom = rtcNewGeometry(mImpl->device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
    mImpl->check("rtcNewGeometry(sphere)");
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), centres.size()));
    if (!v) {
        rtcReleaseGeometry(geom);
        mImpl->check("rtcSetNewGeometryBuffer");
        throw Error("Embree: cannot allocate sphere buffer");
    }
    for (std::size_t i = 0; i < centres.size(); ++i) {
        v[4 * i + 0] = static_cast<float>(centres[i].x);
        v[4 * i + 1] = static_cast<float>(centres[i].y);
        v[4 * i + 2] = static_cast<float>(centres[i].z);
        v[4 * i + 3] = static_cast<float>(radii[i]);
    }
    rtcCommitGeometry(geom);
    const uint32_t id = rtcAttachGeometry(mImpl->scene, geom);
    rtcReleaseGeometry(geom);
    mImpl->check("spheres");
    return id;
}

void EmbreeScene::commit() {
    rtcCommitScene(mImpl->scene);
    mImpl->check("rtcCommitScene");
    mImpl->committed = true;
}

namespace {

void fillRay(RTCRay& ray, const Vec3d& o, const Vec3d& d, double tNear, double tFar) {
    ray.org_x = static_cast<float>(o.x);
    ray.org_y = static_cast<float>(o.y);
    ray.org_z = static_cast<float>(o.z);
    ray.tnear = static_cast<float>(tNear);
    ray.dir_x = static_cast<float>(d.x);
    ray.dir_y = static_cast<float>(d.y);
    ray.dir_z = static_cast<float>(d.z);
    ray.time = 0;
    ray.tfar = std::isfinite(tFar) ? static_cast<float>(tFar)
                                   : std::numeric_limits<float>::infinity();
    ray.mask = 0xFFFFFFFFu;
    ray.id = 0;
    ray.flags = 0;
}

}  // namespace

bool EmbreeScene::intersect(const Vec3d& origin, const Vec3d& direction, double tNear,
                            double tFar, RayHit& hit) const {
    if (!mImpl->committed) throw Error("EmbreeScene: intersect() before commit()");
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh;
    fillRay(rh.ray, origin, direction, tNear, tFar);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(mImpl->scene, &context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
    hit.t = rh.ray.tfar;
    hit.geometry = rh.hit.geomID;
    hit.primitive = rh.hit.primID;
    hit.u = rh.hit.u;
    hit.v = rh.hit.v;
    hit.ng = {rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z};
    return true;
}

bool EmbreeScene::occluded(const Vec3d& origin, const Vec3d& direction, double tNear,
                           double tFar) const {
    if (!mImpl->committed) throw Error("EmbreeScene: occluded() before commit()");
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRay ray;
    fillRay(ray, origin, direction, tNear, tFar);
    rtcOccluded1(mImpl->scene, &context, &ray);
    // Embree marks an occluded ray by setting tfar to -inf.
    return ray.tfar < 0;
}

}  // namespace rime::render
