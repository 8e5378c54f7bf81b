// Surface geometry of a point set (E, or L/M when they need their own):
// local frames from PCA refined by a weighted least-squares quadratic
// height-field fit in the tangent frame, mean curvature from that fit, and
// particle areas as the inverse 2-D number density (MELP's SA = 1/NDen).
#pragma once

#include "core/device.h"
#include "core/span.h"
#include "core/vec.h"
#include "film/neighborhood.h"
#include "film/particle_set.h"

namespace rime::film {

// For every point A, with neighbours B from `self` (the set's own lists,
// radius `radius`) and weights W(|x_B - x_A|) (3-D quintic):
//  1. n = eigenvector of the smallest eigenvalue of the weighted covariance
//     about the weighted centroid, signed to agree with the incoming N[A]
//     (orientation hint: the previous normal, or the sampler's);
//  2. in the frame (t1, t2, n), fit w = a u^2 + b uv + c v^2 + d u + e v + f;
//  3. N[A] = the fitted surface's normal at (0, 0); H[A] = its mean curvature,
//     positive where the surface bends away from N (a sphere with outward
//     normals has H = 1/R); tangent[A] = t1 of the final frame.
// `tangent` and `curvature` may be empty spans. Points with too few
// neighbours for the fit (fewer than 6 or a singular system) keep the PCA
// normal and get H = 0.
void fitSurfaceFrames(core::Device device, core::Span<const core::Vec3f> positions,
                      const Neighborhood& self, core::Span<core::Vec3f> normals,
                      core::Span<core::Vec3f> tangent, core::Span<float> curvature);

// area[A] = 1 / sum_B W-bar(|T_A(x_A - x_B)|), self included (2-D quintic,
// radius self.radius), the area that gives the set a unit 2-D partition.
void computeAreas(core::Device device, core::Span<const core::Vec3f> positions,
                  core::Span<const core::Vec3f> normals, const Neighborhood& self,
                  core::Span<float> area);

// Frames, curvature (where the set carries them) and areas of a whole set.
void updateGeometry(ParticleSet& set, const Neighborhood& self);

}  // namespace rime::film
