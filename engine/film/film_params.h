// Physical and numerical parameters of the thin-film simulator (FilmSolver), SI units. Every
// default is a physical value or a documented choice (docs/design/film.md has the reasons at
// more length). Scenes override them. MELP is [Deng2022].
#pragma once

#include <cstdint>

#include "core/vec.h"

namespace rime::film {

// The discrete Laplacian of Gamma in eq. (9) (surfactant_solve.h).
enum class SurfactantLaplacian {
    AdjointOfGradient,  // div*_s(grad_s Gamma): the supplement's composition, two passes per
                        // product
    Pair,               // eq. (12)'s pair Laplacian (as lap_s T): compact, one pass per product
};

// The surface divergence that thins L's film in eq. (3) (updateThicknessAndTemperature).
enum class ThicknessDivergence {
    // eq. (12)'s divergence of E's velocity at E (what eq. (9) sees), Shepard-averaged to L
    SurfaceOperator,
    // the trace of L's APIC matrix in its tangent plane (the gather's fitted gradient)
    AffineTrace,
};

// The right preconditioner of the eq. (9) solve (multigrid.h).
enum class SurfactantPreconditioner {
    None,
    Multigrid,  // aggregation multigrid V-cycle (the pair Laplacian only; None with the other)
};

struct FilmParams {
    // --- liquid and surfactant ---
    double density = 1000.0;           // rho, kg/m^3 (water)
    double gasConstant = 8.314462618;  // Rbar, J/(mol K)
    // gamma0 of the EOS gamma = gamma0 - s Rbar T Gamma: pure water at 20 C (MELP's 0.07275).
    double surfaceTension0 = 0.07275;  // N/m
    // s, the Marangoni amplification. With Gamma0 = 1e-7 mol/m^2 (MELP's soap load) the EOS's
    // thermal coefficient |d gamma/dT| = s Rbar Gamma0 equals pure water's 1.5e-4 N/(m K) at
    // s = 1.5e-4 / (8.314 * 1e-7) = 180. It also puts gamma at 298 K near 0.028 N/m, the
    // measured surface tension of soap solutions (0.025-0.035). MELP uses 1000.
    double marangoniScale = 180.0;

    // --- air ---
    double ambientPressure = 101325.0;  // p_out, Pa
    double airDensity = 1.204;          // kg/m^3 at 20 C
    // Normal inertia per area = rho eta + airDensity * airAddedMassLength: the air the film
    // pushes when it moves normally (potential flow; on a sphere's l = 2 mode inside plus
    // outside give rho_air R (1/2 + 1/3) = 0.83 rho_air R, i.e. 0.04 m for R = 5 cm). It
    // outweighs a 500 nm film 100:1 and sets the capillary-wave speed. Tangential motion does
    // not drag potential flow along, so tangential inertia is the film's own rho eta.
    double airAddedMassLength = 0.04;  // m
    // Linear air drag per area on the velocity relative to the wind, kg/(m^2 s): the Stokes
    // boundary-layer value rho_air sqrt(nu_air omega / 2) at omega ~ 100 rad/s (the shape
    // modes of a 5 cm bubble).
    double airDrag = 0.033;
    core::Vec3f wind{0.0f, 0.0f, 0.0f};       // m/s
    core::Vec3f gravity{0.0f, 0.0f, -9.81f};  // m/s^2
    // Gravity on the normal motion. Off for closed bubbles (MELP): the enclosed air's weight and
    // buoyancy are not modelled, and a whole bubble falling is camera work, not film motion.
    // Tangentially gravity always acts (drainage).
    bool gravityOnNormal = false;

    // --- temperature: a prescribed ambient field the film relaxes to (MELP's Temperature()) ---
    double ambientTemperature = 298.15;      // K at referencePoint
    core::Vec3f temperatureGradient{};       // K/m
    core::Vec3f referencePoint{};            // m
    // A free bubble's ambient field moves with its centroid (the gradient stays across the
    // bubble as it sinks or drifts); films held by a wire keep the field fixed in space.
    bool temperatureFollowsFilm = true;
    double temperatureRelaxationRate = 1.0;  // 1/s (MELP: heat_capacity_param = 1)

    // --- thickness ---
    // Relaxation of the Lagrangian L thickness toward the splatted thickness (E volume / E
    // area) at L, 1/s (MELP's 0.2): ties eta_L to where the L particles actually are.
    double thicknessRelaxationRate = 0.2;
    double minThickness = 20e-9;    // m (MELP's clamp; black film below ~30 nm)
    double maxThickness = 8000e-9;  // m (MELP's clamp)

    // --- numerics ---
    double supportFactor = 4.0;  // kernel support h = supportFactor * dx_E (MELP, [S])
    double advectiveCfl = 1.0;   // dt <= cfl * dx_E / max |v|
    // The capillary force: implicit in the normal displacement (capillary_implicit.h), or
    // explicit (symplectic Euler, bound by the fastest resolved wave).
    bool capillaryImplicit = true;
    // beta of the implicit step's linearisation: 1/4 is the trapezoidal rule. With the corrector
    // the step converges to the trapezoidal rule with the true force whatever beta; without it,
    // beta above 1/4 keeps the step stable where J underestimates the stiffness, at the cost of
    // a damping first order in dt (capillary_implicit.h).
    double capillaryImplicitWeight = 0.25;
    // One Newton correction with the curvature fitted at the predicted surface
    // (correctCapillary): the trapezoidal rule with the true capillary force at both ends.
    bool capillaryCorrector = true;
    double capillaryTolerance = 1e-7;  // relative residual of the implicit solve
    // Accuracy, implicit step: capillary waves of this wavelength and longer get at least
    // capillaryStepsPerPeriod substeps per period (dt <= lambda / (N c), c = sqrt(2 gamma / m)).
    // 5 cm is the l = 6 mode of a 5 cm bubble; its period is resolved in 8 substeps (the
    // trapezoidal rule's phase error there is 5 %, longer waves less).
    double capillaryWavelength = 0.05;  // m
    double capillaryStepsPerPeriod = 8.0;
    // Stability, explicit step: dt <= cfl * dx_E / sqrt(2 gamma / m_n). Measured on the 1200-E
    // bubble (no guard, 40 substeps): stable at 2 (and below), blown up at 3
    // (FilmSolverStudy.CapillaryStabilityBoundary in rime_studies), so 1 leaves a factor of 2.
    double capillaryCfl = 1.0;
    double definitenessMargin = 0.5;  // keep dt^2 k1 X Gamma* <= margin (c0 < 0 in eq. (9))
    // eq. (3)'s divergence. The affine trace sees the grid-scale tangential mode of the band at
    // full strength and thins the film in its stripes: the dilation limit binds from frame 8 at
    // 200k L without XSPH (the surface operator: not in 9 frames), and a frame earlier at 2M L,
    // where it binds either way (docs/design/film.md).
    ThicknessDivergence thicknessDivergence = ThicknessDivergence::SurfaceOperator;
    // The L -> E momentum splat with APIC's affine term C_p (x_e - x_p) (true) or without (PIC).
    // APIC keeps a rigid rotation (99 % after 10 substeps without drag; PIC 83 %), and PIC does
    // not remove the 2M band either (docs/design/film.md).
    bool affineSplat = true;
    double dilationLimit = 0.2;    // dt <= dilationLimit / max |div_s v|
    double maxStep = 1.0 / 30.0;   // s
    double normalSmoothing = 0.1;  // XSPH on E's normal velocity (MELP XSPH_V_Norm)
    // XSPH on E's tangential velocity (the supplement's and MELP's XSPH_V_Tang): without it a
    // grid-scale tangential mode grows where the film stretches (docs/design/film.md).
    double tangentialSmoothing = 0.999;
    // E relaxation sweep: shift = -strength dx_E h T(grad n) / n (redistribute.h). Chosen, not
    // tuned: with it the E areas' max/min stayed at 1.001 on the resting bubble and reached
    // 1.13 after 95 substeps of the draining one (1.08 without redistribution by 35 substeps).
    double redistributionStrength = 0.25;
    double redistributionCap = 0.2;  // max E shift per step, in dx_E (MELP)
    // L's spreading toward uniform coverage (lagrangian_spreading.h): the diffusivity of the
    // shift down the coverage gradient, m^2/s, and its cap per substep in dx_E; 0 turns it off.
    double lagrangianSpreading = 5e-5;
    double lagrangianSpreadingCap = 0.05;
    // eq. (9), relative residual. On the bubble (200 K/m) and the dome in wind, 1e-8 leaves the
    // state after 30 substeps as close to a 1e-12 solve as a start one ulp away does (1e-7 does
    // not on the dome), in about a quarter fewer iterations than 1e-10
    // (FilmSolverStudy.SurfactantToleranceAgainstRounding in rime_studies, docs/results/film.md).
    double solverTolerance = 1e-8;
    int solverMaxIterations = 2000;
    // The Laplacian of Gamma in eq. (9). The pair form: the manufactured problems at MELP's
    // amplification converge where the supplement's composition stalls, and the film's runs
    // are far less sensitive to rounding (docs/design/film.md).
    SurfactantLaplacian surfactantLaplacian = SurfactantLaplacian::Pair;
    // Multigrid on E from multigridMinRows E points up: unpreconditioned BiCGSTAB needs
    // iterations in proportion to 1/h (docs/design/film.md). Below, the cycle and its launches
    // cost more than the iterations it saves, on the CPU and more so on a GPU, where it pays
    // only at 120 000 E (2M L): see BM_FilmSolverFrame's solver:1 and solver:2,
    // docs/results/film.md.
    SurfactantPreconditioner surfactantPreconditioner = SurfactantPreconditioner::Multigrid;
    int64_t multigridMinRows = 50000;
    // eq. (9) (with the pair Laplacian) and the implicit capillary system solved on their
    // assembled matrices, by the BiCGSTAB whose products and dot products share passes: 3
    // launches an iteration instead of 7, and eq. (9)'s product reads 12 bytes a pair instead
    // of 24. false: the matrix-free products (docs/design/film.md).
    bool assembledSolves = true;
    // With assembledSolves, on CUDA: the unpreconditioned solves' iterations in one kernel on
    // one thread-block cluster, up to 4 096 rows (KrylovOptions::persistentKernel;
    // docs/design/film.md).
    bool persistentSolves = true;

    // --- stability guard ---
    double speedLimit = 20.0;  // m/s: twice the Culick speed of a 500 nm film
    int maxReductions = 10;    // substep halvings before giving up

    // k1 of eq. (9): kappa = dt * k1.
    double marangoniStiffness() const { return 2.0 * gasConstant * marangoniScale / density; }
};

}  // namespace rime::film
