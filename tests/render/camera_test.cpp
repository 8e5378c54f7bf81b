#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "render/camera.h"
#include "render/sampling.h"

namespace {
using namespace rime::render;

TEST(Camera, PinholeCentreAndCornersFollowTheFieldOfView) {
    CameraDesc d;
    d.position = {1, 2, 3};
    d.lookAt = {1, 2, -7};
    d.verticalFovDegrees = 90;
    const Camera cam(d, 200, 100);
    Vec3d o, dir;
    cam.generateRay(100, 50, 0.5, 0.5, o, dir);
    EXPECT_NEAR(dir.z, -1, 1e-15);
    EXPECT_NEAR(length(o - d.position), 0, 0);
    cam.generateRay(100, 0, 0.5, 0.5, o, dir);  // top edge: 45° up
    EXPECT_NEAR(dir.y, std::sqrt(0.5), 1e-12);
    cam.generateRay(200, 50, 0.5, 0.5, o, dir);  // right edge: tan = 2 (aspect 2)
    EXPECT_NEAR(dir.x / -dir.z, 2, 1e-12);
    EXPECT_GT(dir.x, 0);  // +x is to the right when looking down −z with +y up
}

TEST(Camera, ThinLensRaysMeetOnTheFocusPlane) {
    CameraDesc d;
    d.position = {0, 0, 0};
    d.lookAt = {0, 0, -1};
    d.apertureRadius = 0.1;
    d.focusDistance = 5;
    const Camera cam(d, 64, 64);
    Vec3d pinO, pinD;
    CameraDesc pin = d;
    pin.apertureRadius = 0;
    Camera(pin, 64, 64).generateRay(10.3, 40.7, 0, 0, pinO, pinD);
    const Vec3d focus = pinO + pinD * (5 / -pinD.z);
    for (double u : {0.1, 0.5, 0.9}) {
        Vec3d o, dir;
        cam.generateRay(10.3, 40.7, u, 1 - u, o, dir);
        EXPECT_NEAR(o.z, 0, 1e-15);
        EXPECT_LE(std::hypot(o.x, o.y), 0.1 + 1e-12);
        const Vec3d p = o + dir * ((focus.z - o.z) / dir.z);
        EXPECT_NEAR(length(p - focus), 0, 1e-12);
    }
}

TEST(Camera, RejectsDegenerateSetups) {
    CameraDesc d;
    EXPECT_THROW(Camera(d, 0, 10), rime::InputError);
    d.up = {0, 0, 1};  // parallel to the view direction −z
    EXPECT_THROW(Camera(d, 10, 10), rime::InputError);
    d = CameraDesc{};
    d.verticalFovDegrees = 180;
    EXPECT_THROW(Camera(d, 10, 10), rime::InputError);
    d = CameraDesc{};
    d.focusDistance = 0;
    EXPECT_THROW(Camera(d, 10, 10), rime::InputError);
}

}  // namespace
