// Transfers between the dense material set L and the sparse surface set E,
// all as gathers over cached neighbourhoods (no atomics, deterministic), with
// the 3-D quintic kernel W of support h (MELP [Deng2022]: h = 4 dx_E):
//
//  L -> E, conservative (volume, surfactant amount, momentum): each L
//   particle p hands its amount out with weights W(p,e) / S_p, where
//   S_p = sum_e W(p,e) over p's E neighbours, so sum_e out_e = sum_p amount_p
//   exactly up to rounding (MELP's per-L normalisation).
//  L -> E, intensive (temperature, a field's value at E points): the
//   kernel-weighted (Shepard) average sum_p W q_p / sum_p W.
//  E -> L, APIC-style gather: velocity v_p and affine matrix C_p from the
//   W-weighted linear fit v_e ~ v_p + C_p (x_e - x_p) over p's E neighbours,
//   C_p = B D^-1 with B = sum w (v_e - v_bar)(u_e - u_bar)^T and
//   D = sum w (u_e - u_bar)(u_e - u_bar)^T in p's tangent coordinates u (the E
//   points lie on the surface, so D is rank 2 in 3-D). Centring on the
//   weighted mean makes affine fields along the surface exact also where
//   sum w (x_e - x_p) != 0, which APIC's B-spline weights guarantee on a grid
//   and scattered E points do not.
#pragma once

#include "core/device.h"
#include "core/span.h"
#include "core/vec.h"
#include "surface/neighborhood.h"
#include "surface/open_edge.h"
#include "surface/particle_set.h"

namespace rime::surface {

// S_p = sum over p's E neighbours (lToE) of W(|x_p - x_e|); 0 marks an
// orphan L particle (no E within h), whose amounts no E point receives.
void transferWeightSums(core::Device d, core::Span<const core::Vec3f> lPositions,
                        core::Span<const core::Vec3f> ePositions, const Neighborhood& lToE,
                        core::Span<float> sums);

// out_e = sum_p amount_p W(p,e) / S_p over e's L neighbours (eToL). Sums in
// double; the result is rounded once.
void splatConservative(core::Device d, core::Span<const core::Vec3f> ePositions,
                       core::Span<const core::Vec3f> lPositions, const Neighborhood& eToL,
                       core::Span<const float> weightSums, core::Span<const float> amount,
                       core::Span<float> out);
void splatConservative(core::Device d, core::Span<const core::Vec3f> ePositions,
                       core::Span<const core::Vec3f> lPositions, const Neighborhood& eToL,
                       core::Span<const float> weightSums, core::Span<const core::Vec3f> amount,
                       core::Span<core::Vec3f> out);

// out_e = sum_p W q_p / sum_p W over e's L neighbours; `fallback` where e has none.
void interpolateShepard(core::Device d, core::Span<const core::Vec3f> ePositions,
                        core::Span<const core::Vec3f> lPositions, const Neighborhood& eToL,
                        core::Span<const float> q, float fallback, core::Span<float> out);

// One field of a fused Shepard average: q on L, `fallback` where e has no L neighbour.
struct ShepardField {
    core::Span<const float> q;
    float fallback = 0.0f;
    core::Span<float> out;
};
inline constexpr int kMaxShepardFields = 3;

// interpolateShepard of up to kMaxShepardFields fields in one pass over eToL (the weights
// evaluated once per pair): each out has the bits the single-field call gives.
void interpolateShepard(core::Device d, core::Span<const core::Vec3f> ePositions,
                        core::Span<const core::Vec3f> lPositions, const Neighborhood& eToL,
                        const ShepardField* fields, int count);

// APIC gather of E velocities onto L: velocity, affine rows C_x, C_y, C_z.
// Needs L normals (for the tangent plane of D). L particles without E
// neighbours get zero velocity and C = 0. With `edge` (an open film's wire), the images of the E
// points near it enter the fit with their velocity reversed (open_edge.h): the fitted velocity
// is the one that vanishes at the wire, so L does not drift across it.
void gatherApic(core::Device d, const ParticleSet& e, ParticleSet& l, const Neighborhood& lToE,
                const OpenEdge* edge = nullptr);

}  // namespace rime::surface
