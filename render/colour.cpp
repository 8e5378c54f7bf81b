#include "render/colour.h"

#include "core/error.h"

namespace rime::render {
namespace {

void checkWhite(const Vec3d& w) {
    if (!(std::isfinite(w.x) && std::isfinite(w.y) && std::isfinite(w.z) && w.x > 0 && w.y > 0 &&
          w.z > 0)) {
        throw InputError("colour: a white point needs finite, positive X, Y and Z");
    }
}

}  // namespace

Matrix3 rec709ToXyz() { return inverse(kXyzToRec709); }

Vec3d rec709WhiteXyz() { return rec709ToXyz() * Vec3d{1, 1, 1}; }

Matrix3 bradfordAdaptation(const Vec3d& sourceWhite, const Vec3d& destinationWhite) {
    checkWhite(sourceWhite);
    checkWhite(destinationWhite);
    const Vec3d s = kBradford * sourceWhite, d = kBradford * destinationWhite;
    return inverse(kBradford) * diagonal({d.x / s.x, d.y / s.y, d.z / s.z}) * kBradford;
}

}  // namespace rime::render
