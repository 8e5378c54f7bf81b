#include "granular/box_solver.h"

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <sstream>

namespace rime::granular {

namespace {

using SpMat = Eigen::SparseMatrix<double>;
using Vec = Eigen::VectorXd;
using Mat3 = Eigen::Matrix3d;
using Triplets = std::vector<Eigen::Triplet<double>>;

// ---- grid --------------------------------------------------------------

struct Grid {
    int nx, ny;
    double hx, hy;
    int n() const { return nx * ny; }
    int id(int i, int j) const { return j * nx + i; }
    // Control-volume extents: half cells on walls.
    double wx(int i) const { return (i == 0 || i == nx - 1) ? 0.5 * hx : hx; }
    double wy(int j) const { return (j == 0 || j == ny - 1) ? 0.5 * hy : hy; }
};

double carnahanStarling(double nu) {
    return (nu + nu * nu + nu * nu * nu - nu * nu * nu * nu) / std::pow(1.0 - nu, 3);
}

// (2.17): ν linearised about ν̄ in p/T.
double volumeFraction(double nuBar, double pOverT) {
    const double k = std::pow(1.0 - nuBar, 4) /
                     (std::pow(nuBar, 4) - 4.0 * std::pow(nuBar, 3) + 4.0 * nuBar * nuBar +
                      4.0 * nuBar + 1.0);
    return nuBar + (pOverT - carnahanStarling(nuBar)) * k;
}

// ---- globalised Newton ---------------------------------------------------

double secondsSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A steady problem r(x) = 0 in gradient form: r = -dE/dx for a discrete
// functional E, rows weighted by their control volumes, so that the Jacobian
// is symmetric; with the symmetric positive definite mass matrix M of the
// relaxation M dx/dτ = r, each implicit-Euler step solves the symmetric
// system (M/dτ - dr/dx) dx = r, which is positive definite whenever dτ is
// small or x is near a stable state.
struct NonlinearSystem {
    int size = 0;
    // Residual r(x) and, if jac != nullptr, the lower triangle of its
    // symmetric Jacobian dr/dx. Entries that are exactly zero may be left
    // out: the pattern may change, and is re-analysed when it does.
    std::function<void(const Vec& x, Vec& r, SpMat* jac)> evaluate;
    SpMat mass;  // lower triangle, within the pattern of the Jacobian's local blocks
    // r_k / volume_k is the residual per unit area, judged in the max norm.
    Vec volume;
    // Whether x lies in the admissible set (e.g. T^{1/2} > 0).
    std::function<bool(const Vec& x)> admissible = [](const Vec&) { return true; };
};

struct NewtonResult {
    int iterations = 0;
    int factorizations = 0;
    int unstableModes = -1;  // if asked for: negative eigenvalues of -dr/dx at the end
    std::vector<double> history;
    double assemblySeconds = 0.0, linearSeconds = 0.0;
};

std::string formatHistory(const std::vector<double>& h) {
    std::ostringstream os;
    os.precision(3);
    os << std::scientific;
    for (size_t k = 0; k < h.size(); ++k) os << (k ? ", " : "") << h[k];
    return os.str();
}

bool samePattern(const SpMat& a, const SpMat& b) {
    if (a.rows() != b.rows() || a.cols() != b.cols() || a.nonZeros() != b.nonZeros()) return false;
    return std::equal(a.outerIndexPtr(), a.outerIndexPtr() + a.outerSize() + 1,
                      b.outerIndexPtr()) &&
           std::equal(a.innerIndexPtr(), a.innerIndexPtr() + a.nonZeros(), b.innerIndexPtr());
}

// The linear solves of the continuation: sparse LDL^T with an AMD ordering
// (the systems are symmetric, and AMD separates components that decouple),
// whose symbolic analysis is redone only when the pattern changes. Should
// LDL^T meet an indefinite system it cannot handle without pivoting (a zero
// pivot, or an inaccurate solution), the step falls back to pivoting LU.
//
// The factorisation is most of the cost, and between consecutive steps the
// matrix changes little (Q moves by a bounded amount, dτ by a bounded
// factor). So a step first tries the last factorisation as a preconditioner
// of BiCGSTAB on the current matrix, to the relative accuracy rtol the
// caller asks for; only if that does not converge in a few iterations is the
// matrix factorised afresh. Each step solves its own implicit-Euler (or
// Newton) system, not a lagged one.
class LinearSolver {
public:
    // a: lower triangle of the symmetric matrix; dtau: the step it was built with.
    bool solve(const SpMat& a, const Vec& b, Vec& x, double dtau, int& factorizations,
               double rtol) {
        // The last factorisation is a good preconditioner while the mass
        // term M/dτ has changed little, or is negligible on both.
        const bool close = (dtau < 3.0 * mDtau && dtau > mDtau / 3.0) ||
                           (dtau > 1e3 && mDtau > 1e3);
        if (mFactored && close && samePattern(a, mPattern) &&
            preconditionedBicgstab(a, b, x, rtol, 8))
            return true;
        if (!mAnalysed || !samePattern(a, mPattern)) {
            mLdlt.analyzePattern(a);
            mPattern = a;
            mAnalysed = true;
        }
        ++factorizations;
        mLdlt.factorize(a);
        mFactored = mLdlt.info() == Eigen::Success;
        mDtau = dtau;
        if (mFactored) {
            x = mLdlt.solve(b);
            if (x.allFinite() && residualNorm(a, b, x) <= 1e-8 * b.norm()) return true;
            // Refine once: a nearly singular pivot leaves a poor first solve.
            if (x.allFinite() && preconditionedBicgstab(a, b, x, rtol, 12)) return true;
        }
        mFactored = false;
        Eigen::SparseLU<SpMat, Eigen::COLAMDOrdering<int>> lu;
        const SpMat full = a.selfadjointView<Eigen::Lower>();
        lu.compute(full);
        if (lu.info() != Eigen::Success) return false;
        x = lu.solve(b);
        return x.allFinite();
    }

private:
    static double residualNorm(const SpMat& a, const Vec& b, const Vec& x) {
        return (b - a.selfadjointView<Eigen::Lower>() * x).norm();
    }

    // Right-preconditioned BiCGSTAB (van der Vorst), from x = M^{-1} b.
    bool preconditionedBicgstab(const SpMat& a, const Vec& b, Vec& x, double rtol,
                                int maxIterations) {
        const double bNorm = b.norm();
        if (bNorm == 0.0) {
            x = Vec::Zero(b.size());
            return true;
        }
        auto mul = [&](const Vec& v) { return Vec(a.selfadjointView<Eigen::Lower>() * v); };
        x = mLdlt.solve(b);
        Vec r = b - mul(x);
        const Vec rHat = r;
        Vec p = Vec::Zero(b.size()), v = Vec::Zero(b.size());
        double rho = 1.0, alpha = 1.0, omega = 1.0;
        for (int it = 0; it < maxIterations; ++it) {
            if (r.norm() <= rtol * bNorm) return x.allFinite();
            const double rhoNew = rHat.dot(r);
            if (rhoNew == 0.0 || omega == 0.0) return false;
            p = r + (rhoNew / rho) * (alpha / omega) * (p - omega * v);
            const Vec pHat = mLdlt.solve(p);
            v = mul(pHat);
            alpha = rhoNew / rHat.dot(v);
            const Vec sv = r - alpha * v;
            if (sv.norm() <= rtol * bNorm) {
                x += alpha * pHat;
                return x.allFinite();
            }
            const Vec sHat = mLdlt.solve(sv);
            const Vec t = mul(sHat);
            const double tt = t.squaredNorm();
            if (tt == 0.0) return false;
            omega = t.dot(sv) / tt;
            x += alpha * pHat + omega * sHat;
            r = sv - omega * t;
            rho = rhoNew;
        }
        return r.norm() <= rtol * bNorm && x.allFinite();
    }

    Eigen::SimplicialLDLT<SpMat, Eigen::Lower, Eigen::AMDOrdering<int>> mLdlt;
    SpMat mPattern;
    bool mAnalysed = false, mFactored = false;
    double mDtau = 0.0;
};

// Pseudo-transient continuation: implicit-Euler steps of the relaxation
// M dx/dτ = r(x), the dynamics the steady equations come from. The step dτ
// is set so that x changes by about maxChange (max norm) per step: early on
// that follows the relaxation from the start, step by step, whatever the
// grid; once x settles the change falls, dτ grows (at most 10x per step) and
// the iteration becomes Newton's method with quadratic convergence. A step
// that changes x by more than twice maxChange is redone with a smaller dτ.
// Steps are also cut back to stay admissible (u > 0) and finite. The
// residual is not required to fall: along the relaxation near the
// isotropic-nematic instability it rises while the free energy falls.
// Cancellation and progress: BoxProblem::interrupter and BoxProblem::onStep.
struct StepHooks {
    const core::Interrupter* interrupter = nullptr;
    const std::function<void(const char*, int, double, double)>* onStep = nullptr;
    const char* name = "";
};

NewtonResult solveNonlinear(const NonlinearSystem& sys, Vec& x, int maxIterations, double rtol,
                            double dtau0, double maxChange, const char* what,
                            const StepHooks& hooks, bool countUnstable = false) {
    NewtonResult out;
    Vec r(sys.size), rTry(sys.size), dx;
    SpMat jac;
    auto norm = [&](const Vec& v) { return (v.array() / sys.volume.array()).abs().maxCoeff(); };
    auto t0 = std::chrono::steady_clock::now();
    sys.evaluate(x, r, &jac);
    out.assemblySeconds += secondsSince(t0);
    double rNorm = norm(r);
    out.history.push_back(rNorm);
    const double target = rtol * std::max(1.0, rNorm);
    double dtau = dtau0;
    LinearSolver linear;
    int attempts = 0;
    while (rNorm > target) {
        if (hooks.interrupter) hooks.interrupter->poll();
        if (out.iterations >= maxIterations || attempts >= 4 * maxIterations || dtau < 1e-11) {
            std::ostringstream os;
            os << "granular: " << what << " did not converge in " << out.iterations
               << " iterations (residual " << rNorm << ", target " << target
               << "); residual history: " << formatHistory(out.history);
            throw ConvergenceError(os.str(), out.history);
        }
        ++attempts;
        t0 = std::chrono::steady_clock::now();
        const SpMat a = SpMat((1.0 / dtau) * sys.mass - jac).triangularView<Eigen::Lower>();
        out.assemblySeconds += secondsSince(t0);
        t0 = std::chrono::steady_clock::now();
        // Inexact Newton: the solve's relative accuracy tightens with the
        // residual (Eisenstat-Walker style), 1e-4 far away, 1e-10 at the end.
        const double eta = std::clamp(1e-2 * rNorm / out.history.front(), 1e-10, 1e-4);
        const bool solved = linear.solve(a, r, dx, dtau, out.factorizations, eta);
        out.linearSeconds += secondsSince(t0);
        if (!solved) {
            dtau *= 0.25;
            continue;
        }
        const double change = dx.lpNorm<Eigen::Infinity>();
        if (change > 2.0 * maxChange) {
            // Too large a jump to be the relaxation's: redo it shorter.
            dtau *= std::max(0.1, maxChange / change);
            continue;
        }
        t0 = std::chrono::steady_clock::now();
        double step = 1.0;
        bool accepted = false;
        for (; step > 1e-3; step *= 0.5) {
            const Vec xTry = x + step * dx;
            if (!sys.admissible(xTry)) continue;
            sys.evaluate(xTry, rTry, nullptr);
            if (!rTry.allFinite()) continue;
            x = xTry;
            accepted = true;
            break;
        }
        out.assemblySeconds += secondsSince(t0);
        if (!accepted) {
            dtau *= 0.1;
            continue;
        }
        ++out.iterations;
        if (step == 1.0) {
            // Grow at most 2x while x still moves by a fair fraction of the
            // limit (the change is not linear in dτ near the instability;
            // faster growth overshoots and costs a redone step); 10x once the
            // changes are Newton corrections far below it.
            const double room = maxChange / std::max(change, 1e-300);
            dtau *= std::clamp(0.7 * room, 0.2, room > 20.0 ? 10.0 : 2.0);
            dtau = std::min(dtau, 1e15);
        } else {
            dtau *= 0.5 * step;
        }
        t0 = std::chrono::steady_clock::now();
        sys.evaluate(x, r, &jac);
        out.assemblySeconds += secondsSince(t0);
        rNorm = norm(r);
        out.history.push_back(rNorm);
        if (hooks.onStep && *hooks.onStep)
            (*hooks.onStep)(hooks.name, out.iterations, rNorm, target);
    }
    if (countUnstable) {
        // Stability of the state reached: the relaxation M dx/dτ = r is
        // linearly stable iff -dr/dx (symmetric) is positive definite, and by
        // Sylvester's law of inertia its negative eigenvalues are as many as
        // the negative pivots of an LDL^T factorisation.
        t0 = std::chrono::steady_clock::now();
        const SpMat a = SpMat(-jac).triangularView<Eigen::Lower>();
        Eigen::SimplicialLDLT<SpMat, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt(a);
        ++out.factorizations;
        out.unstableModes =
            ldlt.info() == Eigen::Success ? int((ldlt.vectorD().array() < 0.0).count()) : -1;
        out.linearSeconds += secondsSince(t0);
    }
    return out;
}

// ---- Q-tensor algebra ------------------------------------------------------

// Unknowns per node: q = (Qxx, Qyy, Qxy, Qxz, Qyz); Qzz = -Qxx - Qyy.
constexpr int kQ = 5;

Mat3 toMatrix(const double* q) {
    Mat3 m;
    m << q[0], q[2], q[3], q[2], q[1], q[4], q[3], q[4], -q[0] - q[1];
    return m;
}

std::array<double, kQ> components(const Mat3& m) {
    return {m(0, 0), m(1, 1), m(0, 1), m(0, 2), m(1, 2)};
}

const std::array<Mat3, kQ>& basis() {
    static const std::array<Mat3, kQ> e = [] {
        std::array<Mat3, kQ> b;
        for (int k = 0; k < kQ; ++k) {
            double q[kQ] = {0, 0, 0, 0, 0};
            q[k] = 1.0;
            b[k] = toMatrix(q);
        }
        return b;
    }();
    return e;
}

// Bulk term of (2.13): (ν* - ν) Q - (b/α)(Q² - tr(Q²)/3 I) + (c/α) Q tr(Q²).
Mat3 bulk(const Mat3& q, double a, double b, double c) {
    const Mat3 q2 = q * q;
    const double t2 = q2.trace();
    return a * q - b * (q2 - t2 / 3.0 * Mat3::Identity()) + c * t2 * q;
}

Mat3 bulkDerivative(const Mat3& q, const Mat3& e, double a, double b, double c) {
    const double t2 = (q * q).trace();
    const double te = (q * e).trace();
    return a * e - b * (q * e + e * q - 2.0 / 3.0 * te * Mat3::Identity()) +
           c * (t2 * e + 2.0 * te * q);
}

// The orientational jump at a wall with unit inward normal n: (2.24) for
// oblate grains (homeotropic), (2.25) for prolate ones (degenerate planar).
Mat3 jump(const Mat3& q, const Eigen::Vector3d& n, bool oblate) {
    const Mat3 id = Mat3::Identity();
    if (oblate) return q - n * n.transpose() + id / 3.0;
    const Mat3 p = id - n * n.transpose();
    const Mat3 pqp = p * q * p;
    return q - pqp + 0.5 * pqp.trace() * p - 0.5 * p + id / 3.0;
}

// The mixed part of (2.14)'s ∇·[(I + φQ)∇u]: the off-diagonal diffusivity φQ_xy. It is added
// as minus the gradient of the cell energy φ Q_xy ∂_x u ∂_y u h_x h_y over the grid's cells, with
// cell gradients from the four corners and Q_xy their mean, so the Jacobian stays symmetric
// (the T solve factorises it as LDLᵀ) and, with the 5-point diagonal part, the whole operator
// is minus the gradient of ½∫∇u·(I + φQ)∇u: consistent, second order. Q_xz and Q_yz do not
// enter: nothing varies along z.
void addCrossDiffusion(const Grid& g, const Vec& qFull, double phi, const Vec& u, Vec& r,
                       Triplets* t) {
    for (int j = 0; j + 1 < g.ny; ++j)
        for (int i = 0; i + 1 < g.nx; ++i) {
            const int c[4] = {g.id(i, j), g.id(i + 1, j), g.id(i, j + 1), g.id(i + 1, j + 1)};
            double qxy = 0;
            for (int k : c) qxy += 0.25 * qFull[kQ * k + 2];
            const double w = phi * qxy * g.hx * g.hy;
            if (w == 0.0) continue;
            // ∂_x u and ∂_y u of the cell as linear forms in the corner values.
            const double gxw[4] = {-0.5 / g.hx, 0.5 / g.hx, -0.5 / g.hx, 0.5 / g.hx};
            const double gyw[4] = {-0.5 / g.hy, -0.5 / g.hy, 0.5 / g.hy, 0.5 / g.hy};
            double gx = 0, gy = 0;
            for (int a = 0; a < 4; ++a) {
                gx += gxw[a] * u[c[a]];
                gy += gyw[a] * u[c[a]];
            }
            for (int a = 0; a < 4; ++a) {
                r[c[a]] -= w * (gxw[a] * gy + gx * gyw[a]);
                if (!t) continue;
                for (int b = 0; b < 4; ++b)
                    if (c[b] <= c[a])
                        t->emplace_back(c[a], c[b], -w * (gxw[a] * gyw[b] + gxw[b] * gyw[a]));
            }
        }
}

}  // namespace

double BoxSolution::meanNu() const {
    double sum = 0.0, area = 0.0;
    for (int j = 0; j < ny; ++j) {
        for (int i = 0; i < nx; ++i) {
            const double w = ((i == 0 || i == nx - 1) ? 0.5 : 1.0) *
                             ((j == 0 || j == ny - 1) ? 0.5 : 1.0);
            sum += w * nu[index(i, j)];
            area += w;
        }
    }
    return sum / area;
}

BoxSolution solveBox(const BoxProblem& pr) {
    DerivedConstants dc = deriveConstants(pr.grain);
    if (pr.epsilonOverride) {
        if (!(*pr.epsilonOverride > 0.0)) throw InputError("granular: epsilon must be positive");
        dc.epsilon = *pr.epsilonOverride;
    }
    checkMeanVolumeFraction(pr.nuBar);
    auto fail = [](const std::string& m) { throw InputError("granular: " + m); };
    if (pr.nx < 5 || pr.ny < 5) {
        std::ostringstream os;
        os << "grid too small: need at least 5 x 5 nodes, got " << pr.nx << " x " << pr.ny;
        fail(os.str());
    }
    if (!(pr.lx > 0.0 && pr.ly > 0.0)) fail("box lengths l_x and l_y must be positive");
    if (!(pr.delta > 0.0)) fail("delta must be positive");
    if (!(pr.gamma > 0.0)) fail("gamma must be positive");
    // |φ| ≤ 1 keeps I + φQ positive definite for any admissible Q (eigenvalues in
    // [-1/3, 2/3]): the diffusion stays elliptic.
    if (!(std::abs(pr.varphi) <= 1.0)) fail("varphi must lie in [-1, 1]");
    if (pr.pressure && !(*pr.pressure > 0.0)) fail("pressure must be positive");
    if (!(pr.initialPseudoTimeStep > 0.0)) fail("initial pseudo-time step must be positive");
    if (!(pr.maxChangePerStep > 0.0)) fail("maximum change per pseudo-time step must be positive");

    const Grid g{pr.nx, pr.ny, pr.lx / (pr.nx - 1), pr.ly / (pr.ny - 1)};
    const int n = g.n();
    const double invEps2 = 1.0 / (dc.epsilon * dc.epsilon);
    const double invBeta = 1.0 / dc.beta;
    const double invZeta = 1.0 / dc.zeta;

    const auto start = std::chrono::steady_clock::now();
    // ---- T^{1/2}: (2.14) with (2.18), finite volumes on half cells at walls.
    // Inward normal flux at a wall node: u/β - I/(ζ u), with I = (λω)² = 1
    // on the vibrating walls (normal to y) and 0 on the static ones. Rows are
    // multiplied by the control volume, which makes the Jacobian symmetric.
    // The full Q at every node (kQ per node), read by the T residual when φ ≠ 0 and set up
    // with the orientation solve below.
    Vec qFull = Vec::Zero(kQ * n);
    const double phi = pr.varphi;
    NonlinearSystem sysT;
    sysT.size = n;
    sysT.volume.resize(n);
    for (int j = 0; j < g.ny; ++j)
        for (int i = 0; i < g.nx; ++i) sysT.volume[g.id(i, j)] = g.wx(i) * g.wy(j);
    sysT.mass.resize(n, n);
    {
        Triplets t;
        for (int k = 0; k < n; ++k) t.emplace_back(k, k, sysT.volume[k]);
        sysT.mass.setFromTriplets(t.begin(), t.end());
    }
    sysT.admissible = [](const Vec& u) { return (u.array() > 0.0).all(); };
    sysT.evaluate = [&](const Vec& u, Vec& r, SpMat* jac) {
        Triplets t;
        if (jac) t.reserve(5 * n);
        for (int j = 0; j < g.ny; ++j) {
            for (int i = 0; i < g.nx; ++i) {
                const int k = g.id(i, j);
                const double wx = g.wx(i), wy = g.wy(j), vol = wx * wy;
                double res = -u[k] * invEps2 * vol, diag = -invEps2 * vol;
                // A face of length `across` at distance h: flux across/h D (u_n - u), D the
                // face's normal diffusivity 1 + φ Q_nn of (2.14) (Q_xx on x-faces, Q_yy on
                // y-faces, averaged over the face's two nodes).
                auto face = [&](int kn, double h, double across, int component) {
                    const double dn =
                        1.0 + phi * 0.5 * (qFull[kQ * k + component] + qFull[kQ * kn + component]);
                    const double c = across / h * dn;
                    res += c * (u[kn] - u[k]);
                    diag -= c;
                    if (jac && kn < k) t.emplace_back(k, kn, c);
                };
                if (i > 0) face(g.id(i - 1, j), g.hx, wy, 0);
                if (i < g.nx - 1) face(g.id(i + 1, j), g.hx, wy, 0);
                if (j > 0) face(g.id(i, j - 1), g.hy, wx, 1);
                if (j < g.ny - 1) face(g.id(i, j + 1), g.hy, wx, 1);
                auto wall = [&](double input, double across) {
                    res -= (u[k] * invBeta - input * invZeta / u[k]) * across;
                    diag -= (invBeta + input * invZeta / (u[k] * u[k])) * across;
                };
                if (i == 0 || i == g.nx - 1) wall(0.0, wy);
                if (j == 0 || j == g.ny - 1) wall(1.0, wx);
                r[k] = res;
                if (jac) t.emplace_back(k, k, diag);
            }
        }
        if (phi != 0.0) addCrossDiffusion(g, qFull, phi, u, r, jac ? &t : nullptr);
        if (jac) {
            jac->resize(n, n);
            jac->setFromTriplets(t.begin(), t.end());
        }
    };
    // Start: the 1-D balance at a vibrating wall with no gradient, T = β/ζ,
    // is far too hot inside; a uniform T = (λω)²/4 is a neutral guess. T has
    // one solution, so its continuation need not be faithful: a change of
    // T^{1/2} by 1 per step only guards Newton's first steps.
    Vec u = Vec::Constant(n, 0.5);
    BoxSolution s;
    s.nx = g.nx;
    s.ny = g.ny;
    s.lx = pr.lx;
    s.ly = pr.ly;
    s.constants = dc;
    s.T.resize(n);
    s.nu.resize(n);
    // T^{1/2} from the current u (and, for φ ≠ 0, the current Q), then p and ν.
    auto solveTemperature = [&] {
        const NewtonResult resT =
            solveNonlinear(sysT, u, pr.maxIterations, pr.tolerance, pr.initialPseudoTimeStep,
                           1.0, "temperature (2.14)",
                           StepHooks{pr.interrupter, &pr.onStep, "temperature"});
        s.iterationsT += resT.iterations;
        s.residualHistoryT.insert(s.residualHistoryT.end(), resT.history.begin(),
                                  resT.history.end());
        s.assemblySeconds += resT.assemblySeconds;
        s.linearSolveSeconds += resT.linearSeconds;
        s.factorizations += resT.factorizations;
        for (int k = 0; k < n; ++k) s.T[k] = u[k] * u[k];

        // ---- p: (2.17) is linear in p/T, so <ν> = ν̄ gives p = CS(ν̄)/<1/T>.
        if (pr.pressure) {
            s.pressure = *pr.pressure;
        } else {
            double sum = 0.0, area = 0.0;
            for (int j = 0; j < g.ny; ++j)
                for (int i = 0; i < g.nx; ++i) {
                    const double w = g.wx(i) * g.wy(j);
                    sum += w / s.T[g.id(i, j)];
                    area += w;
                }
            s.pressure = carnahanStarling(pr.nuBar) / (sum / area);
        }
        for (int k = 0; k < n; ++k) s.nu[k] = volumeFraction(pr.nuBar, s.pressure / s.T[k]);
    };

    // ---- Q: (2.13) with (2.23) on the vibrating walls; zero jump (strong
    // anchoring) on the static walls, see docs/granular.md.
    //
    // Gradient form. With Q_zz = -Q_xx - Q_yy, the derivative of the free
    // energy with respect to q = (Q_xx, Q_yy, Q_xy, Q_xz, Q_yz) is P applied
    // to the tensor residual's (xx, yy, xy, xz, yz) components, P = [2 1; 1 2]
    // on (xx, yy) and 2 on the rest (the xx row is R_xx - R_zz). Rows are P
    // times the residual times the control volume, and the components a
    // static wall fixes are not unknowns; the Jacobian is then symmetric.
    const bool oblate = pr.grain.shapeFactor < 0.0;
    const bool sphere = pr.grain.shapeFactor == 0.0;
    const double d2 = pr.delta * pr.delta;
    const Eigen::Vector3d ex(1, 0, 0), ey(0, 1, 0);
    static constexpr double kP[kQ][kQ] = {{2, 1, 0, 0, 0}, {1, 2, 0, 0, 0}, {0, 0, 2, 0, 0},
                                          {0, 0, 0, 2, 0}, {0, 0, 0, 0, 2}};
    // Which components are fixed at a static-wall node: all five for oblate
    // grains; Qxx, Qxy, Qxz for prolate ones (the jump (2.25) with n = x
    // does not involve Qyy - Qzz and Qyz). The diagonal-only option fixes
    // the off-diagonals at 0 everywhere.
    auto fixedComponent = [&](int i, int c) {
        if (pr.diagonalOnly && c >= 2) return true;
        if (i != 0 && i != g.nx - 1) return false;
        return oblate || c == 0 || c == 2 || c == 3;
    };
    // slot[kQ k + c]: the unknown holding component c at node k, or -1.
    std::vector<int> slot(kQ * n, -1);
    int nq = 0;
    for (int j = 0; j < g.ny; ++j)
        for (int i = 0; i < g.nx; ++i)
            for (int c = 0; c < kQ; ++c)
                if (!fixedComponent(i, c)) slot[kQ * g.id(i, j) + c] = nq++;
    // The full Q (declared above), fixed components at their anchored values (a zero jump on
    // a static wall), the rest from the start below.
    if (pr.initialAlignment != InitialAlignment::Isotropic) {
        const int axis = pr.initialAlignment == InitialAlignment::X   ? 0
                         : pr.initialAlignment == InitialAlignment::Y ? 1
                                                                      : 2;
        Eigen::Vector3d d = Eigen::Vector3d::Zero();
        d[axis] = 1.0;
        const Mat3 seed = pr.seedOrder * (d * d.transpose() - Mat3::Identity() / 3.0);
        const std::array<double, kQ> c = components(seed);
        for (int k = 0; k < n; ++k)
            for (int m = 0; m < kQ; ++m) qFull[kQ * k + m] = c[m];
    }
    if (pr.diagonalOnly)
        for (int k = 0; k < n; ++k)
            for (int c = 2; c < kQ; ++c) qFull[kQ * k + c] = 0.0;
    if (!sphere) {
        const Mat3 anchored =
            oblate ? Mat3(ex * ex.transpose() - Mat3::Identity() / 3.0) : Mat3::Zero();
        for (int j = 0; j < g.ny; ++j)
            for (int i : {0, g.nx - 1}) {
                const int k = g.id(i, j);
                if (!oblate) qFull[kQ * k] = -1.0 / 3.0;  // Q_xx, the others 0
                for (int c = 0; c < kQ; ++c)
                    if (fixedComponent(i, c) && (oblate || c != 0))
                        qFull[kQ * k + c] = components(anchored)[c];
            }
    }
    auto scatter = [&](const Vec& x) {
        for (int k = 0; k < kQ * n; ++k)
            if (slot[k] >= 0) qFull[k] = x[slot[k]];
    };
    // T first: with φ = 0 it does not depend on Q (the coupled Jacobian is block-triangular);
    // with φ ≠ 0 it sees the starting Q, and the loop below couples the two.
    solveTemperature();

    NonlinearSystem sysQ;
    sysQ.size = nq;
    sysQ.volume.resize(nq);
    sysQ.mass.resize(nq, nq);
    auto buildQMass = [&] {
        // The relaxation (2.2) with zero mean flow: dQ/dt = Γ H with
        // Γ ∝ 1/(ν T^{1/2}) and H ∝ ν T (...), i.e. T^{1/2} dQ/dt = R in the
        // units of (2.13): mobility T^{-1/2}, in gradient form P T^{1/2} vol.
        Triplets t;
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                const int k = g.id(i, j);
                const double vol = g.wx(i) * g.wy(j), m = std::sqrt(s.T[k]) * vol;
                for (int row = 0; row < kQ; ++row) {
                    const int sr = slot[kQ * k + row];
                    if (sr < 0) continue;
                    sysQ.volume[sr] = vol;
                    for (int c = 0; c < kQ; ++c) {
                        const int sc = slot[kQ * k + c];
                        if (sc >= 0 && sc <= sr && kP[row][c] != 0.0)
                            t.emplace_back(sr, sc, m * kP[row][c]);
                    }
                }
            }
        sysQ.mass.setFromTriplets(t.begin(), t.end());
    };
    buildQMass();
    sysQ.evaluate = [&](const Vec& x, Vec& r, SpMat* jac) {
        scatter(x);
        Triplets t;
        if (jac) t.reserve(20 * nq);
        for (int j = 0; j < g.ny; ++j) {
            for (int i = 0; i < g.nx; ++i) {
                const int k = g.id(i, j);
                const Mat3 q = toMatrix(qFull.data() + kQ * k);
                const double tk = s.T[k];
                const double wx = g.wx(i), wy = g.wy(j), vol = wx * wy;
                // Residual matrix R = δ² div(T grad Q) - T bulk(Q) times the
                // control volume, and its derivative (columns = basis).
                Mat3 res =
                    -tk * vol * bulk(q, dc.nuStar - s.nu[k], pr.bOverAlpha, pr.cOverAlpha);
                std::array<Mat3, kQ> dres;
                for (int c = 0; c < kQ; ++c)
                    dres[c] = -tk * vol *
                              bulkDerivative(q, basis()[c], dc.nuStar - s.nu[k], pr.bOverAlpha,
                                             pr.cOverAlpha);
                struct Coupling {
                    int kn;
                    double coef;
                };
                std::array<Coupling, 4> nbs;
                int nnb = 0;
                auto face = [&](int kn, double h, double across) {
                    const double coef = d2 * 0.5 * (tk + s.T[kn]) * across / h;
                    res += coef * (toMatrix(qFull.data() + kQ * kn) - q);
                    for (int c = 0; c < kQ; ++c) dres[c] -= coef * basis()[c];
                    nbs[nnb++] = {kn, coef};
                };
                if (i > 0) face(g.id(i - 1, j), g.hx, wy);
                if (i < g.nx - 1) face(g.id(i + 1, j), g.hx, wy);
                if (j > 0) face(g.id(i, j - 1), g.hy, wx);
                if (j < g.ny - 1) face(g.id(i, j + 1), g.hy, wx);
                // (2.23) on the vibrating walls: inward flux T_w² [[Q]]/γ, the
                // gradient of the surface energy T_w²/(2γ) |[[Q]]|² ((2.24) and
                // (2.25) are affine orthogonal projections of Q).
                if (j == 0 || j == g.ny - 1) {
                    const Eigen::Vector3d nrm = j == 0 ? ey : Eigen::Vector3d(-ey);
                    const double coef = d2 * tk * tk / pr.gamma * wx;
                    const Mat3 j0 = jump(Mat3::Zero(), nrm, oblate);
                    res -= coef * jump(q, nrm, oblate);
                    for (int c = 0; c < kQ; ++c)
                        dres[c] -= coef * (jump(basis()[c], nrm, oblate) - j0);
                }
                const std::array<double, kQ> rc = components(res);
                std::array<std::array<double, kQ>, kQ> dc5;  // dc5[c][component]
                for (int c = 0; c < kQ; ++c) dc5[c] = components(dres[c]);
                for (int row = 0; row < kQ; ++row) {
                    const int sr = slot[kQ * k + row];
                    if (sr < 0) continue;
                    double v = 0.0;
                    for (int m = 0; m < kQ; ++m) v += kP[row][m] * rc[m];
                    r[sr] = v;
                    if (!jac) continue;
                    // Exact zeros are left out: with a diagonal Q the five
                    // components decouple into (xx, yy), xy, xz and yz.
                    for (int c = 0; c < kQ; ++c) {
                        const int sc = slot[kQ * k + c];
                        if (sc < 0 || sc > sr) continue;
                        double d = 0.0;
                        for (int m = 0; m < kQ; ++m) d += kP[row][m] * dc5[c][m];
                        if (d != 0.0) t.emplace_back(sr, sc, d);
                    }
                    // d(res)/d(q_nb, c) = coef E_c, whose P-row is P[row][c].
                    for (int m = 0; m < nnb; ++m)
                        for (int c = 0; c < kQ; ++c) {
                            const int sc = slot[kQ * nbs[m].kn + c];
                            if (sc >= 0 && sc < sr && kP[row][c] != 0.0)
                                t.emplace_back(sr, sc, nbs[m].coef * kP[row][c]);
                        }
                }
            }
        }
        if (jac) {
            jac->resize(nq, nq);
            jac->setFromTriplets(t.begin(), t.end());
        }
    };
    if (!sphere && nq > 0) {
        Vec qv(nq);
        for (int k = 0; k < kQ * n; ++k)
            if (slot[k] >= 0) qv[slot[k]] = qFull[k];
        auto solveOrientation = [&] {
            const NewtonResult resQ = solveNonlinear(
                sysQ, qv, pr.maxIterations, pr.tolerance, pr.initialPseudoTimeStep,
                pr.maxChangePerStep, "orientation (2.13)",
                StepHooks{pr.interrupter, &pr.onStep, "orientation"}, true);
            scatter(qv);
            s.iterationsQ += resQ.iterations;
            s.residualHistoryQ.insert(s.residualHistoryQ.end(), resQ.history.begin(),
                                      resQ.history.end());
            s.assemblySeconds += resQ.assemblySeconds;
            s.linearSolveSeconds += resQ.linearSeconds;
            s.factorizations += resQ.factorizations;
            s.unstableModes = resQ.unstableModes;
        };
        solveOrientation();
        if (phi != 0.0) {
            // φ ≠ 0 couples T to Q through (2.14). Block Gauss-Seidel: T with Q fixed, then Q
            // with T (and so p and ν) fixed, until the orientation residual at the latest T
            // is within the tolerance, i.e. both equations hold at once. T depends on Q only
            // through φQ, weakly (section 2: "no discernible influence"), so few sweeps do.
            Vec r(nq);
            for (int sweep = 1;; ++sweep) {
                solveTemperature();
                buildQMass();
                sysQ.evaluate(qv, r, nullptr);
                const double rNorm = (r.array() / sysQ.volume.array()).abs().maxCoeff();
                const double target = pr.tolerance * std::max(1.0, s.residualHistoryQ.front());
                s.couplingSweeps = sweep;
                if (rNorm <= target) break;
                if (sweep == 50) {
                    std::ostringstream os;
                    os << "granular: the T-Q coupling (varphi = " << phi
                       << ") did not converge in 50 sweeps (orientation residual " << rNorm
                       << ", target " << target << ")";
                    throw ConvergenceError(os.str(), s.residualHistoryQ);
                }
                solveOrientation();
            }
        }
    }
    if (sphere) qFull.setZero();
    const Vec& qv = qFull;

    // Free energy of the solution (see BoxSolution::freeEnergy).
    {
        double e = 0.0;
        auto qAt = [&](int k) { return toMatrix(qv.data() + kQ * k); };
        for (int j = 0; j < g.ny; ++j) {
            for (int i = 0; i < g.nx; ++i) {
                const int k = g.id(i, j);
                const Mat3 q = qAt(k), q2 = q * q;
                const double t2 = q2.trace(), t3 = (q2 * q).trace();
                const double a = dc.nuStar - s.nu[k];
                e += g.wx(i) * g.wy(j) * s.T[k] *
                     (0.5 * a * t2 - pr.bOverAlpha / 3.0 * t3 + 0.25 * pr.cOverAlpha * t2 * t2);
                if (i + 1 < g.nx) {
                    const double tf = 0.5 * (s.T[k] + s.T[g.id(i + 1, j)]);
                    e += 0.5 * d2 * tf * (qAt(g.id(i + 1, j)) - q).squaredNorm() / g.hx * g.wy(j);
                }
                if (j + 1 < g.ny) {
                    const double tf = 0.5 * (s.T[k] + s.T[g.id(i, j + 1)]);
                    e += 0.5 * d2 * tf * (qAt(g.id(i, j + 1)) - q).squaredNorm() / g.hy * g.wx(i);
                }
                if (j == 0 || j == g.ny - 1) {
                    const Eigen::Vector3d nrm = j == 0 ? ey : Eigen::Vector3d(-ey);
                    e += g.wx(i) * 0.5 * d2 * s.T[k] * s.T[k] / pr.gamma *
                         jump(q, nrm, oblate).squaredNorm();
                }
            }
        }
        s.freeEnergy = sphere ? 0.0 : e;
    }

    s.Qxx.resize(n);
    s.Qyy.resize(n);
    s.Qzz.resize(n);
    s.Qxy.resize(n);
    s.Qxz.resize(n);
    s.Qyz.resize(n);
    s.S.resize(n);
    for (int k = 0; k < n; ++k) {
        const double* q = qv.data() + kQ * k;
        s.Qxx[k] = q[0];
        s.Qyy[k] = q[1];
        s.Qzz[k] = -q[0] - q[1];
        s.Qxy[k] = q[2];
        s.Qxz[k] = q[3];
        s.Qyz[k] = q[4];
        // S is 3/2 of the largest eigenvalue of Q (section 3).
        Eigen::SelfAdjointEigenSolver<Mat3> es(toMatrix(q), Eigen::EigenvaluesOnly);
        s.S[k] = 1.5 * es.eigenvalues().maxCoeff();
    }
    s.solveSeconds = secondsSince(start);
    return s;
}

}  // namespace rime::granular
