// The stability guard: advanceTo's substeps, each checked and, on a failure, rolled back and
// retaken at half the step. Compiled by nvcc in CUDA builds.
#include "film/stability_guard.h"

#include <algorithm>
#include <optional>
#include <sstream>

#include "core/error.h"
#include "core/log.h"
#include "core/parallel.h"
#include "film/capillary_implicit.h"
#include "film/film_solver.h"
#include "film/tangential.h"

namespace rime::film {

using surface::Attr;
using surface::Neighborhood;
using surface::ParticleSet;
using surface::settleDeferred;

// The guard's three scans in one pass over max(L, E) indices: L's and E's particle checks
// (ParticleCheck) and the lowest E index whose EOS surface tension is not positive, each -1
// for none. Minima, exact in any order: the values of scanParticles twice and
// firstNonPositiveTensionInto.
namespace {

struct Faults {
    int64_t l = ParticleCheck::kNone, e = ParticleCheck::kNone, tension = ParticleCheck::kNone;
};
struct FirstFaults {
    RIME_XPU_INLINE Faults operator()(const Faults& a, const Faults& b) const {
        return {a.l < b.l ? a.l : b.l, a.e < b.e ? a.e : b.e,
                a.tension < b.tension ? a.tension : b.tension};
    }
};

}  // namespace

void guardScansInto(core::Device d, const ParticleCheck lCheck, int64_t nl,
                    const ParticleCheck eCheck, const ParticleSet& e, const float* conc,
                    FilmParams p, int64_t* lFault, int64_t* eFault, int64_t* tension) {
    const float* T = e.data<Attr::Temperature>();
    const double sR = p.marangoniScale * p.gasConstant;
    const int64_t ne = e.size();
    constexpr int64_t none = ParticleCheck::kNone;
    core::ReduceThen(
        d, ne > nl ? ne : nl, Faults{},
        RIME_XPU_LAMBDA(int64_t i)->Faults {
            Faults f;
            if (i < nl) f.l = lCheck.fault(i);
            if (i < ne) {
                f.e = eCheck.fault(i);
                if (!(surfaceTension(p.surfaceTension0, sR, T[i], conc[i]) > 0.0)) f.tension = i;
            }
            return f;
        },
        FirstFaults{},
        RIME_XPU_LAMBDA(const Faults& f) {
            *lFault = f.l == none ? -1 : f.l;
            *eFault = f.e == none ? -1 : f.e;
            *tension = f.tension == none ? -1 : f.tension;
        });
}

// The lowest E index whose EOS surface tension is not positive (too hot or too much surfactant
// for gamma0 - s Rbar T Gamma), or -1, left on the device at *out.
void firstNonPositiveTensionInto(core::Device d, const ParticleSet& e, const float* conc,
                                 FilmParams p, int64_t* out) {
    const float* T = e.data<Attr::Temperature>();
    const double sR = p.marangoniScale * p.gasConstant;
    const int64_t none = e.size();
    core::ReduceThen(
        d, e.size(), none,
        RIME_XPU_LAMBDA(int64_t i)->int64_t {
            return surfaceTension(p.surfaceTension0, sR, T[i], conc[i]) > 0.0 ? none : i;
        },
        RIME_XPU_LAMBDA(int64_t a, int64_t b)->int64_t { return a < b ? a : b; },
        RIME_XPU_LAMBDA(int64_t first) { *out = first == none ? -1 : first; });
}

int64_t firstNonPositiveTension(core::Device d, const ParticleSet& e, const float* conc,
                                FilmParams p) {
    return core::readBack<int64_t>(
        d, [&](int64_t* out) { firstNonPositiveTensionInto(d, e, conc, p, out); });
}

// The guard cuts a forced substep above this multiple of the stability limit, and rejects a
// substep in which a particle moved more than kGuardDisplacement dx_E (L would leave E's
// neighbourhoods; the advective limit allows advectiveCfl = 1 dx_E).
constexpr double kGuardStepFactor = 2.0;
constexpr double kGuardDisplacement = 2.0;
// The guard's cut is undone one halving at a time, after this many accepted substeps since the
// last cut or undo: a single thin spot must not halve the rest of a long run.
constexpr uint64_t kGuardRecoverySteps = 10;

void FilmSolver::queueSave(int slot) {
    mE.copyTo(mSaved[slot].e);
    mL.copyTo(mSaved[slot].l);
}

void FilmSolver::saveHostState(int slot) {
    mSaved[slot].gasVolume = mGasVolume;
    mSaved[slot].maxDilation = mMaxDilation;
}

void FilmSolver::rollBackSubstep(int slot) {
    mE = mSaved[slot].e.to(mDevice);
    mL = mSaved[slot].l.to(mDevice);
    mGasVolume = mSaved[slot].gasVolume;
    mMaxDilation = mSaved[slot].maxDilation;
    rederiveSurface();
}

std::string FilmSolver::guardMessage(const GuardFinding& f, bool onE, double dt) const {
    const ParticleSet& set = onE ? mE : mL;
    int64_t id = f.index;
    core::deviceCopy(&id, core::Device::Cpu, set.data<Attr::Id>() + f.index, mDevice, sizeof(id));
    std::ostringstream m;
    m << "film: step " << mStep << " (t = " << mTime << " s, substep " << dt
      << " s): " << (onE ? "E" : "L") << " particle id " << id << ": ";
    if (f.quantity == "thickness")
        m << "thickness " << f.value << " m outside [" << mP.minThickness << ", " << mP.maxThickness
          << "] m";
    else if (f.quantity == "speed")
        m << "speed " << f.value << " m/s above the limit " << mP.speedLimit << " m/s";
    else if (f.quantity == "surface tension")
        m << "surface tension gamma0 - s Rbar T Gamma <= 0 (too hot or too much surfactant for "
             "marangoniScale "
          << mP.marangoniScale << ")";
    else if (f.quantity == "E neighbours")
        m << "no E particle within " << mH << " m (it left the surface)";
    else
        m << f.quantity << " is not finite";
    return m.str();
}

void FilmSolver::advanceTo(double target, const core::Interrupter* interrupter) {
    if (target < mTime) throw Error("film: cannot step back in time");
    int failuresInARow = 0;
    auto reduce = [&](const std::string& failure) {
        ++mReductions;
        if (++failuresInARow > mP.maxReductions)
            throw Error(failure + "; the guard cut the substep " +
                        std::to_string(mP.maxReductions) + " times and it still fails");
        mDtScale *= 0.5;
        mDtScaleStep = mStep;
        core::logWarning(failure, "; substep halved");
    };
    // The limits of the next substep, from the last substep's read-back (none at first and after
    // a restore: then limits() measures them, one more wait).
    std::optional<StepLimits> next;
    // Whether mSaved[mSaveSlot] holds the state now (the end of this call's last accepted
    // substep, or what a restore put back); at the call's start it is re-saved, since the state
    // may have been changed from outside since.
    bool saved = false;
    // Deferred lists (FilmSetup::deferListSizes) need the guard's saved state to redo a substep
    // whose lists outgrew their room; that redo builds its lists the waiting way.
    const bool mayDefer = mSetup.deferListSizes && mSetup.guard && mDevice == core::Device::Cuda;
    bool waitForLists = false;
    while (mTime < target) {
        const double remaining = target - mTime;
        mPhases.restart();
        const StepLimits measured = next ? *next : limits();
        next.reset();
        mPhases.mark("step limits");
        const double limit = measured.limit();
        const bool forced = mSetup.timeStep > 0;
        const double dt = landingSubstep(remaining, (forced ? mSetup.timeStep : limit) * mDtScale);
        // A forced step far beyond the stability limit is cut before it can pollute the state
        // (its growth may stay inside every bound for several steps).
        const double stable = measured.stability();
        if (mSetup.guard && forced && dt > kGuardStepFactor * stable) {
            std::ostringstream m;
            m << "film: step " << mStep << " (t = " << mTime << " s): the forced substep " << dt
              << " s exceeds " << kGuardStepFactor << " x the stability limit " << stable << " s";
            reduce(m.str());
            continue;
        }
        if (mSetup.guard && !saved) {
            queueSave(mSaveSlot);
            saveHostState(mSaveSlot);
            saved = true;
        }
        mPhases.mark("guard: save state");
        runSubstep(dt, mayDefer && !waitForLists);
        // Every check's scan and the next limits stay on the device; one copy reads them all.
        const Readback scan = readBack(dt, mSetup.guard, mSetup.guard ? 1 - mSaveSlot : -1);
        mPhases.mark("read back");
        if (mListsPending) {
            // Before the guard's checks: everything since the lists were built read them.
            mListsPending = false;
            bool outgrew = false;
            const std::array<Neighborhood*, 3> batch = listBatch();
            for (int q = 0; q < 3; ++q)
                outgrew = settleDeferred(*batch[q], scan.lists, q) || outgrew;
            if (outgrew) {
                ++mListRebuilds;
                rollBackSubstep(mSaveSlot);
                waitForLists = true;
                continue;
            }
        }
        waitForLists = false;
        if (mSetup.guard) {
            std::string failure;
            GuardFinding f = describeFault(mDevice, scan.lFault, mL.span<Attr::Position>(),
                                           mL.span<Attr::Velocity>(), mL.span<Attr::Thickness>(),
                                           mWeightSums.span());
            if (!f.ok) failure = guardMessage(f, false, dt);
            if (f.ok) {
                f = describeFault(mDevice, scan.eFault, mE.span<Attr::Position>(),
                                  mE.span<Attr::Velocity>(), mE.span<Attr::Thickness>(), {});
                if (!f.ok) failure = guardMessage(f, true, dt);
            }
            if (failure.empty()) {
                const int64_t i = scan.tension;
                if (i >= 0) {
                    GuardFinding g;
                    g.ok = false;
                    g.index = i;
                    g.quantity = "surface tension";
                    failure = guardMessage(g, true, dt);
                }
            }
            if (failure.empty()) {
                const double moved = std::max(scan.speedE, scan.speedL) * dt;
                if (moved > kGuardDisplacement * mSpacing) {
                    std::ostringstream m;
                    m << "film: step " << mStep << " (t = " << mTime << " s, substep " << dt
                      << " s): a particle moved " << moved << " m, more than " << kGuardDisplacement
                      << " dx_E = " << kGuardDisplacement * mSpacing << " m";
                    failure = m.str();
                }
            }
            if (failure.empty() && !mLastSolve.converged) {
                std::ostringstream m;
                m << "film: step " << mStep << " (t = " << mTime << " s, substep " << dt
                  << " s): the eq. (9) solve stopped at residual " << mLastSolve.residual
                  << " after " << mLastSolve.iterations << " iterations (tolerance "
                  << mP.solverTolerance << ")";
                failure = m.str();
            }
            if (failure.empty() && !mLastCapillarySolve.converged) {
                std::ostringstream m;
                m << "film: step " << mStep << " (t = " << mTime << " s, substep " << dt
                  << " s): the implicit capillary solve stopped at residual "
                  << mLastCapillarySolve.residual << " after " << mLastCapillarySolve.iterations
                  << " iterations (tolerance " << mP.capillaryTolerance << ")";
                failure = m.str();
            }
            if (failure.empty() && !mLastCapillaryCorrection.converged) {
                std::ostringstream m;
                m << "film: step " << mStep << " (t = " << mTime << " s, substep " << dt
                  << " s): the capillary corrector's solve stopped at residual "
                  << mLastCapillaryCorrection.residual << " after "
                  << mLastCapillaryCorrection.iterations << " iterations (tolerance "
                  << mP.capillaryTolerance << ")";
                failure = m.str();
            }
            mPhases.mark("guard: checks");
            if (!failure.empty()) {
                rollBackSubstep(mSaveSlot);  // the slot still holds what is now the state
                reduce(failure);
                continue;
            }
            // The end state saved beside the read-back is the next substep's start.
            mSaveSlot = 1 - mSaveSlot;
            saveHostState(mSaveSlot);
        }
        next = limitsFrom(scan);
        failuresInARow = 0;
        mTime = dt == remaining ? target : mTime + dt;
        ++mStep;
        if (mDtScale < 1.0 && mStep - mDtScaleStep >= kGuardRecoverySteps) {
            mDtScale = std::min(1.0, 2.0 * mDtScale);
            mDtScaleStep = mStep;
        }
        if (interrupter) interrupter->poll();
    }
}

}  // namespace rime::film
