// The thin-film simulator: a film (a closed bubble, a dome on the ground, a film between two
// rings, a flat star in a wire frame; FilmSetup::shape) on MELP-style particles, the sparse
// surface set E (geometry, forces, the eq. (9) solve) and the dense material set L (volume,
// surfactant, momentum, thickness, temperature). docs/design/film.md describes the step.
//
// One substep, in the order of MELP [Deng2022] (docs/design/film.md); on entry E's geometry, the
// L<->E neighbourhoods and the L->E transfer of the current state are up to date:
//   1. normal forces on E (capillary 2*2 gamma H, implicit in the displacement by default,
//      capillary_implicit.h; enclosed gas implicit; drag, optional gravity), XSPH on the normal
//      velocity;
//   2. tangential solve: eq. (9) for Gamma with T(x), velocity update eq. (1);
//   3. E -> L APIC gather (velocity, affine C); L thickness by eq. (3) with E's div_s v, and
//      MELP's relaxation toward the splatted thickness; L temperature relaxes to the ambient
//      field; pinned (boundary) L and E get zero velocity;
//   4. advect E (normal velocity, plus a free bubble's mean velocity tangentially) and L (full
//      velocity); project L onto E's surface (MLS); redistribute E tangentially;
//   5. E geometry, neighbourhoods, L -> E (volume and APIC momentum splatted: tangential
//      velocity = momentum / volume; thickness, Gamma = surfactant / L area and T as Shepard
//      averages of L's).
// Volume and surfactant amounts live on L and are never modified: a material element keeps
// them (eqs. (2), (3) without diffusion), concentrations follow from the areas.
//
// advanceTo() takes substeps limited by time_step.h's limits that land exactly on the target;
// the stability guard (on by default) checks every substep and, on a failure, rolls the substep
// back state before it and halves the step, or throws Error naming the step, quantity and particle.
// Deterministic: gathers in fixed neighbour order, fixed-order reductions (CPU results are
// bit-identical for any thread count).
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <cstddef>
#include <string>
#include <vector>

#include "core/buffer.h"
#include "core/device.h"
#include "core/interrupt.h"
#include "core/phase_timer.h"
#include "core/vec.h"
#include "film/film_params.h"
#include "film/shapes.h"
#include "linalg/krylov.h"
#include "surface/neighborhood.h"
#include "surface/open_edge.h"
#include "surface/pair_table.h"
#include "surface/particle_set.h"
#include "film/time_step.h"
#include "spatial/hash_grid.h"

namespace rime::film {

struct FilmSetup {
    FilmParams params;
    // The film on shapes.h's model, in metres (its dimensions are read in single precision):
    // - sphere, ellipsoid (centred on the origin): closed bubbles;
    // - dome: a hemisphere (height = radius) on the ground plane z = center.z, its foot pinned,
    //   enclosing gas with the ground;
    // - catenoid: an open film between two coaxial rings of `radius` at center.z -+ height / 2
    //   that hold it (their particles are pinned). It starts as the cylinder between the rings
    //   and relaxes to the catenoid, so the neck's formation is part of the run;
    // - star: an open flat film spanning a star-shaped wire frame (the frame's particles are
    //   pinned; docs/design/film-star.md).
    FilmShape shape = FilmShape::sphere(0.05f);
    int64_t eCount = 1200;  // MELP's bubble
    int64_t lCount = 20000;
    double thickness = 500e-9;    // initial eta, m (MELP)
    double concentration = 1e-7;  // initial Gamma, mol/m^2 (MELP)
    bool closed = true;           // encloses gas (p V = const); false for a catenoid or star
    // p - p_out of the gas at the start; NaN: 4 gamma / R of the sphere with the same volume
    // (the equilibrium of a spherical bubble).
    double initialExcessPressure = std::numeric_limits<double>::quiet_NaN();
    double timeStep = 0;  // s; 0 = from the stability limits; > 0 forces it (the guard may cut it)
    bool guard = true;
    // CUDA with the guard on: the neighbour lists built at a substep's end wait for nothing;
    // their sizes come with the substep's one read-back, and a substep in which a list's row
    // outgrew its room is redone with lists that wait (docs/design/film.md, *Deferred list
    // sizes*). The lists, and so every result, are the same either way.
    bool deferListSizes = true;
    // The lists' padded room a row: the last build's longest row times (1 + listRoomSlack),
    // plus 8. A row that outgrows it costs a second search (a waiting build) or a redone
    // substep (a deferred one). Tests set it negative to make that happen.
    double listRoomSlack = 0.125;
};

struct FilmDiagnostics {
    double liquidVolume = 0;        // sum over L of volume, m^3 (double, fixed order)
    double surfactantAmount = 0;    // sum over L of surfactant, mol
    double splattedVolume = 0;      // sum over E of the L->E volume
    double gasExcessPressure = 0;   // p - p_out, Pa (closed films)
    double gasVolume = 0;           // the gas state's volume (integrated normal flux), m^3
    double enclosedVolume = 0;      // the geometric volume of the E surface, m^3
    double area = 0;                // sum over E of area, m^2
    double meanSurfaceTension = 0;  // area-weighted, N/m
    double meanCurvature = 0;       // area-weighted H, 1/m
    double peakSpeed = 0;           // over E and L, m/s
    double minThickness = 0, maxThickness = 0;  // over L, m
};

// The checkpoint's tag of a shape. The tags predate ShapeKind's order and stay as they are, so
// that existing checkpoints still load.
int32_t checkpointShapeTag(ShapeKind k);

class FilmSolver {
public:
    FilmSolver(core::Device device, FilmSetup setup);

    // Substeps up to exactly `time` (s).
    void advanceTo(double time, const core::Interrupter* interrupter = nullptr);
    // One substep of dt without the guard (advanceTo's unit of work).
    void substep(double dt);

    double time() const { return mTime; }
    uint64_t steps() const { return mStep; }
    int guardReductions() const { return mReductions; }
    // Substeps redone because a deferred neighbour list outgrew its room
    // (FilmSetup::deferListSizes).
    int listRebuilds() const { return mListRebuilds; }
    // The guard's current cut of the substep (1: none; halved per failure, doubled back after
    // each 10 accepted substeps).
    double guardStepScale() const { return mDtScale; }
    double lastSubstep() const { return mLastDt; }
    // The limits measured on the current state (what the next automatic substep obeys).
    StepLimits limits() const;
    const linalg::KrylovResult& lastSolve() const { return mLastSolve; }
    const linalg::KrylovResult& lastCapillarySolve() const { return mLastCapillarySolve; }
    double spacing() const { return mSpacing; }  // dx_E
    const FilmSetup& setup() const { return mSetup; }
    core::Device device() const { return mDevice; }

    // E: P, v, N, tangent, area, curvature, thickness, temperature (Shepard averages of L's), id.
    const surface::ParticleSet& eulerian() const { return mE; }
    // L: P, v, N, area (= volume / thickness), volume, surfactant, thickness, temperature, C, id.
    const surface::ParticleSet& lagrangian() const { return mL; }
    // For tests and scene set-up: L's fields may be edited; call refresh() after.
    surface::ParticleSet& lagrangianMutable() { return mL; }
    void refresh() { updateSurface(); }
    // Gamma on E (mol/m^2): the splat of the current state; after a substep, eq. (9)'s solution
    // is in lastConcentration().
    const core::Buffer<float>& concentration() const { return mEConcentration; }
    const core::Buffer<double>& lastConcentration() const { return mGammaSolved; }

    FilmDiagnostics diagnostics() const;

    // Per-stage wall time of advanceTo and substep (off by default: when on, every stage waits
    // for the device; `rime bench film`'s phase breakdown).
    core::PhaseTimer& phaseTimer() { return mPhases; }

    // Everything the next substep depends on (E, L, the enclosed gas, time, step count and the
    // guard's step cut), for `rime sim --resume`: a solver that loads it continues exactly as
    // the one that wrote it. The neighbourhoods and transfers are re-derived (deterministically)
    // from E and L. loadCheckpoint() throws InputError for bytes that are not such a checkpoint
    // or belong to another set-up (other particle counts or shape).
    std::vector<std::byte> checkpoint() const;
    void loadCheckpoint(const std::byte* bytes, std::size_t size);

private:
    // What a substep leaves on the device for the host, brought over in one copy at its end
    // (readBack): the limits of the next substep, this substep's dilation and gas flux, and the
    // guard's scans. Why: each separate read was a wait for the device, 13 a substep at 20k L.
    struct Readback {
        double speedE = 0, speedL = 0, capillarySpeed = 0,
               definitenessRate = 0;  // first: limits() reads these
        double maxDilation = 0, volumeFlux = 0;
        int64_t lFault = -1, eFault = -1, tension = -1;
        // eq. (9)'s, the implicit capillary step's and its corrector's
        linalg::KrylovOutcome surfactantSolve, capillarySolve, capillaryCorrection;
        core::Vec3f drift{};       // E's mean velocity (advectE reads it on the device)
        core::Vec3f ambientShift{};  // a free bubble's centroid shift (its carried T field)
        surface::ListSizes lists;  // a deferred batch's sizes (updateSurface(true))
    };
    // Queues the substep; reads nothing back. deferLists: its closing lists wait for nothing
    // (their sizes come with the read-back; mListsPending).
    void runSubstep(double dt, bool deferLists = false);
    // The one wait of a substep: settles mMaxDilation, mGasVolume and the solves' results (dt:
    // the substep's).
    // saveSlot >= 0: the guard's copy of the substep's end state into that slot is queued
    // beside the limits, so the GPU copies while the host waits.
    Readback readBack(double dt, bool guardScans, int saveSlot = -1);
    // The next substep's limits into *r, and with guardScans the guard's scans (nothing waits).
    void queueLimitInputs(Readback* r, bool guardScans) const;
    StepLimits limitsFrom(const Readback& r) const;
    void updateSurface(bool deferLists = false);
    void rederiveSurface();    // updateSurface on a loaded or rolled-back state, E's velocity kept
    void queueSave(int slot);  // E and L into mSaved[slot] (device copies; nothing waits)
    void saveHostState(int slot);
    void rollBackSubstep(int slot);  // the state of mSaved[slot] (the guard's undo)
    std::string guardMessage(const GuardFinding& f, bool onE, double dt) const;
    double peakParticleSpeed() const;  // m/s, over E and L

    core::Device mDevice;
    FilmSetup mSetup;
    FilmParams mP;
    double mSpacing = 0, mH = 0;
    surface::ParticleSet mE, mL;
    spatial::HashGrid mEGrid, mLGrid;
    surface::Neighborhood mESelf, mLToE, mEToL;
    core::Buffer<float> mWeightSums, mEVolume, mEConcentration, mESplatThickness;
    core::Buffer<double> mGammaSolved;
    core::Buffer<float> mVn, mVnSmooth, mInvMass, mVnStart, mVnMove;
    // The capillary corrector's v*, predicted curvature and work buffers.
    core::Buffer<float> mVnStar, mCorrectorH, mCorrectorV;
    core::Buffer<float> mECoverage;  // L's coverage at E (L's spreading)
    core::Buffer<core::Vec3f> mCorrectorP, mCorrectorN;
    core::Buffer<float> mEDivergence;  // eq. (12)'s div_s v on E, for eq. (3) on L
    // E's geometry products that the next substep's solves read, built with the geometry
    // (updateSurface): eq. (9)'s pair table and the implicit capillary step's Jacobian (per E
    // self pair).
    surface::PairTable mEPairs;
    core::Buffer<float> mCapillaryJacobian;
    core::Buffer<core::Vec3f> mUt, mScratch;
    // Fixed boundaries (Tube, Dome, Star): pinned E and L (on the rings, the foot, the frame),
    // and E kept out of the redistribution (pinned, or within h of one of the star's tips).
    core::Buffer<uint8_t> mEPinned, mLPinned, mEFrozen;
    surface::OpenEdge mEdge;           // an open film's wire (kind None for closed films)
    core::Buffer<float> mEMirrorArea;  // E's areas with the images across the wire
    surface::WireImages wireImages() const { return {mEdge, mEMirrorArea.span()}; }
    core::Vec3f mCenter{};            // the shape's centre, in single precision
    bool mVolumeAboutCenter = false;  // Dome: the gas volume about a point on the ground
    double mGasConstant = 0;          // p V of the enclosed gas, J
    double mGasVolume = 0;            // m^3
    double mMaxDilation = 0;          // max |div_s v| on L, last substep
    double mTime = 0, mLastDt = 0, mDtScale = 1;
    uint64_t mDtScaleStep = 0;  // mStep at the guard's last cut or undo of one
    uint64_t mStep = 0;
    int mReductions = 0;
    int mListRebuilds = 0;
    // After a deferred list build (updateSurface(true)): the lists are to be settled with the
    // read-back's sizes (listBatch()'s order).
    bool mListsPending = false;
    // updateSurface's lists in their batch order: E among L, L among E, E among E.
    std::array<surface::Neighborhood*, 3> listBatch() { return {&mEToL, &mLToE, &mESelf}; }
    linalg::KrylovResult mLastSolve, mLastCapillarySolve, mLastCapillaryCorrection;
    // The guard's saved states: mSaved[mSaveSlot] is the start of the substep being taken; the
    // other receives its end (advanceTo), the next substep's start once it is accepted.
    struct SavedState {
        surface::ParticleSet e, l;
        double gasVolume = 0, maxDilation = 0;
    };
    SavedState mSaved[2];
    int mSaveSlot = 0;
    core::PhaseTimer mPhases;
    core::Buffer<Readback> mReadback;  // one, on the device
};

}  // namespace rime::film
