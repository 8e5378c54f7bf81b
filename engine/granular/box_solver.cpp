#include "granular/box_solver.h"

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/SparseLU>
#include <algorithm>
#include <array>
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

struct NonlinearSystem {
    int size = 0;
    // Residual R(x) and, if jac != nullptr, its Jacobian dR/dx.
    std::function<void(const Vec& x, Vec& r, SpMat* jac)> evaluate;
    // Rows that evolve in pseudo-time (1) or are algebraic constraints (0).
    Vec mass;
    // Whether x lies in the admissible set (e.g. T^{1/2} > 0).
    std::function<bool(const Vec& x)> admissible = [](const Vec&) { return true; };
};

struct NewtonResult {
    int iterations = 0;
    std::vector<double> history;
};

std::string formatHistory(const std::vector<double>& h) {
    std::ostringstream os;
    os.precision(3);
    os << std::scientific;
    for (size_t k = 0; k < h.size(); ++k) os << (k ? ", " : "") << h[k];
    return os.str();
}

// Pseudo-transient continuation (implicit Euler in pseudo-time of dx/dt = R,
// the relaxation the steady equations come from) with switched evolution
// relaxation: the pseudo-time step grows as the residual falls, so the
// iteration turns into Newton near the solution, while early steps follow
// the relaxation from a poor start. A backtracking line search keeps every
// accepted step admissible and residual-decreasing; a step that cannot be
// made so shrinks the pseudo-time step instead.
NewtonResult solveNonlinear(const NonlinearSystem& sys, Vec& x, int maxIterations, double rtol,
                            double dtau0, const char* what) {
    Vec r(sys.size), rTry(sys.size);
    SpMat jac;
    sys.evaluate(x, r, &jac);
    NewtonResult out;
    // Convergence is judged in the max norm (every node), the line search in
    // the 2-norm, for which the Newton direction is a descent direction.
    const double r0 = r.lpNorm<Eigen::Infinity>();
    out.history.push_back(r0);
    const double target = rtol * std::max(1.0, r0);
    double dtau = dtau0;
    Eigen::SparseLU<SpMat, Eigen::COLAMDOrdering<int>> lu;
    double rNorm = r0, r2 = r.norm();
    while (rNorm > target) {
        if (out.iterations >= maxIterations || dtau < 1e-11) {
            std::ostringstream os;
            os << "granular: " << what << " did not converge in " << out.iterations
               << " iterations (residual " << rNorm << ", target " << target
               << "); residual history: " << formatHistory(out.history);
            throw ConvergenceError(os.str(), out.history);
        }
        ++out.iterations;
        SpMat a = -jac;
        for (int k = 0; k < sys.size; ++k)
            if (sys.mass[k] != 0.0) a.coeffRef(k, k) += sys.mass[k] / dtau;
        a.makeCompressed();
        // Re-analysed every time: cheap next to the factorisation, and safe
        // should a caller's pattern change.
        lu.analyzePattern(a);
        lu.factorize(a);
        if (lu.info() != Eigen::Success) {
            dtau *= 0.25;
            out.history.push_back(rNorm);
            continue;
        }
        const Vec dx = lu.solve(r);
        // Backtrack only to stay admissible and finite. The residual is not
        // required to fall: an implicit-Euler step of the relaxation is stable
        // at any size, but near the isotropic-nematic instability, and with
        // the non-normal boundary rows, the residual may rise for a while as
        // the free energy falls; a monotone line search stalls there.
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
        if (!accepted) {
            dtau *= 0.1;
            out.history.push_back(rNorm);
            continue;
        }
        const double n2 = rTry.norm();
        // Switched evolution relaxation: the step grows as the residual
        // falls (later at least 4x per full step, so that a linear or nearly
        // linear problem reaches Newton's regime in a few steps) and shrinks
        // in proportion when it rises.
        const double ratio = r2 / n2;
        if (ratio > 1.0 && step == 1.0) {
            // Grow gently while the pseudo-time step is O(1) (the relaxation
            // from the isotropic start picks the alignment branch there),
            // fast afterwards.
            const double minGrowth = dtau < 10.0 ? 1.5 : 4.0;
            dtau = std::min(dtau * std::max(minGrowth, ratio), 1e15);
        } else if (ratio < 1.0) {
            dtau = std::max(dtau * std::max(0.1, ratio), 1e-12);
        }
        r2 = n2;
        rNorm = rTry.lpNorm<Eigen::Infinity>();
        sys.evaluate(x, r, &jac);
        out.history.push_back(rNorm);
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
    if (pr.varphi != 0.0)
        fail("anisotropic diffusivity (varphi != 0) is not supported yet; the paper uses 0");
    if (pr.pressure && !(*pr.pressure > 0.0)) fail("pressure must be positive");
    if (!(pr.initialPseudoTimeStep > 0.0)) fail("initial pseudo-time step must be positive");

    const Grid g{pr.nx, pr.ny, pr.lx / (pr.nx - 1), pr.ly / (pr.ny - 1)};
    const int n = g.n();
    const double invEps2 = 1.0 / (dc.epsilon * dc.epsilon);
    const double invBeta = 1.0 / dc.beta;
    const double invZeta = 1.0 / dc.zeta;

    // ---- T^{1/2}: (2.14) with (2.18), finite volumes on half cells at walls.
    // Inward normal flux at a wall node: u/β - I/(ζ u), with I = (λω)² = 1
    // on the vibrating walls (normal to y) and 0 on the static ones.
    NonlinearSystem sysT;
    sysT.size = n;
    sysT.mass = Vec::Ones(n);
    sysT.admissible = [](const Vec& u) { return (u.array() > 0.0).all(); };
    sysT.evaluate = [&](const Vec& u, Vec& r, SpMat* jac) {
        Triplets t;
        if (jac) t.reserve(5 * n);
        for (int j = 0; j < g.ny; ++j) {
            for (int i = 0; i < g.nx; ++i) {
                const int k = g.id(i, j);
                const double wx = g.wx(i), wy = g.wy(j);
                double res = -u[k] * invEps2, diag = -invEps2;
                auto face = [&](int kn, double h, double w) {
                    res += (u[kn] - u[k]) / (h * w);
                    diag -= 1.0 / (h * w);
                    if (jac) t.emplace_back(k, kn, 1.0 / (h * w));
                };
                if (i > 0) face(g.id(i - 1, j), g.hx, wx);
                if (i < g.nx - 1) face(g.id(i + 1, j), g.hx, wx);
                if (j > 0) face(g.id(i, j - 1), g.hy, wy);
                if (j < g.ny - 1) face(g.id(i, j + 1), g.hy, wy);
                auto wall = [&](double input, double w) {
                    res -= (u[k] * invBeta - input * invZeta / u[k]) / w;
                    diag -= (invBeta + input * invZeta / (u[k] * u[k])) / w;
                };
                if (i == 0 || i == g.nx - 1) wall(0.0, wx);
                if (j == 0 || j == g.ny - 1) wall(1.0, wy);
                r[k] = res;
                if (jac) t.emplace_back(k, k, diag);
            }
        }
        if (jac) {
            jac->resize(n, n);
            jac->setFromTriplets(t.begin(), t.end());
        }
    };
    // Start: the 1-D balance at a vibrating wall with no gradient, T = β/ζ,
    // is far too hot inside; a uniform T = (λω)²/4 is a neutral guess.
    Vec u = Vec::Constant(n, 0.5);
    const NewtonResult resT = solveNonlinear(sysT, u, pr.maxIterations, pr.tolerance,
                                             pr.initialPseudoTimeStep, "temperature (2.14)");

    BoxSolution s;
    s.nx = g.nx;
    s.ny = g.ny;
    s.lx = pr.lx;
    s.ly = pr.ly;
    s.constants = dc;
    s.iterationsT = resT.iterations;
    s.residualHistoryT = resT.history;
    s.T.resize(n);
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
    s.nu.resize(n);
    for (int k = 0; k < n; ++k) s.nu[k] = volumeFraction(pr.nuBar, s.pressure / s.T[k]);

    // ---- Q: (2.13) with (2.23) on the vibrating walls; zero jump (strong
    // anchoring) on the static walls, see docs/granular.md.
    const bool oblate = pr.grain.shapeFactor < 0.0;
    const bool sphere = pr.grain.shapeFactor == 0.0;
    const double d2 = pr.delta * pr.delta;
    const Eigen::Vector3d ex(1, 0, 0), ey(0, 1, 0);
    const int nq = kQ * n;
    // Which components are fixed at a static-wall node: all five for oblate
    // grains; Qxx, Qxy, Qxz for prolate ones (the jump (2.25) with n = x
    // does not involve Qyy - Qzz and Qyz).
    auto fixedComponent = [&](int c) { return oblate || c == 0 || c == 2 || c == 3; };
    NonlinearSystem sysQ;
    sysQ.size = nq;
    sysQ.mass = Vec::Ones(nq);
    for (int j = 0; j < g.ny; ++j)
        for (int i : {0, g.nx - 1})
            for (int c = 0; c < kQ; ++c)
                if (fixedComponent(c)) sysQ.mass[kQ * g.id(i, j) + c] = 0.0;
    if (pr.diagonalOnly)
        for (int k = 0; k < n; ++k)
            for (int c = 2; c < kQ; ++c) sysQ.mass[kQ * k + c] = 0.0;
    sysQ.evaluate = [&](const Vec& x, Vec& r, SpMat* jac) {
        Triplets t;
        if (jac) t.reserve(45 * n);
        for (int j = 0; j < g.ny; ++j) {
            for (int i = 0; i < g.nx; ++i) {
                const int k = g.id(i, j);
                const double* qk = x.data() + kQ * k;
                const Mat3 q = toMatrix(qk);
                const double tk = s.T[k];
                const double wx = g.wx(i), wy = g.wy(j);
                // Residual matrix R = δ² div(T grad Q) - T bulk(Q), and the
                // 5x5 local block of its derivative (columns = basis).
                Mat3 res = -tk * bulk(q, dc.nuStar - s.nu[k], pr.bOverAlpha, pr.cOverAlpha);
                std::array<Mat3, kQ> dres;
                for (int c = 0; c < kQ; ++c)
                    dres[c] = -tk * bulkDerivative(q, basis()[c], dc.nuStar - s.nu[k],
                                                   pr.bOverAlpha, pr.cOverAlpha);
                struct Coupling {
                    int kn;
                    double coef;
                };
                std::array<Coupling, 4> nbs;
                int nnb = 0;
                auto face = [&](int kn, double h, double w) {
                    const double coef = d2 * 0.5 * (tk + s.T[kn]) / (h * w);
                    res += coef * (toMatrix(x.data() + kQ * kn) - q);
                    for (int c = 0; c < kQ; ++c) dres[c] -= coef * basis()[c];
                    nbs[nnb++] = {kn, coef};
                };
                if (i > 0) face(g.id(i - 1, j), g.hx, wx);
                if (i < g.nx - 1) face(g.id(i + 1, j), g.hx, wx);
                if (j > 0) face(g.id(i, j - 1), g.hy, wy);
                if (j < g.ny - 1) face(g.id(i, j + 1), g.hy, wy);
                // (2.23) on the vibrating walls: inward flux T_w² [[Q]]/γ.
                if (j == 0 || j == g.ny - 1) {
                    const Eigen::Vector3d nrm = j == 0 ? ey : Eigen::Vector3d(-ey);
                    const double coef = d2 * tk * tk / (pr.gamma * wy);
                    const Mat3 j0 = jump(Mat3::Zero(), nrm, oblate);
                    res -= coef * jump(q, nrm, oblate);
                    for (int c = 0; c < kQ; ++c)
                        dres[c] -= coef * (jump(basis()[c], nrm, oblate) - j0);
                }
                const bool staticWall = i == 0 || i == g.nx - 1;
                std::array<double, kQ> rc = components(res);
                std::array<std::array<double, kQ>, kQ> dc5;  // dc5[c][row]
                for (int c = 0; c < kQ; ++c) dc5[c] = components(dres[c]);
                bool rowIsLocalDirichlet[kQ] = {false, false, false, false, false};
                if (staticWall && !sphere) {
                    const Eigen::Vector3d nrm = i == 0 ? ex : Eigen::Vector3d(-ex);
                    const std::array<double, kQ> jq = components(jump(q, nrm, oblate));
                    if (!oblate) {
                        // The free combination Qyy - Qzz: row R_yy - R_zz =
                        // 2 R_yy + R_xx, with no wall flux (natural condition).
                        rc[1] = 2.0 * rc[1] + rc[0];
                        for (int c = 0; c < kQ; ++c) dc5[c][1] = 2.0 * dc5[c][1] + dc5[c][0];
                    }
                    for (int row = 0; row < kQ; ++row) {
                        if (!fixedComponent(row)) continue;
                        rowIsLocalDirichlet[row] = true;
                        rc[row] = jq[row];
                        const Mat3 j0 = jump(Mat3::Zero(), nrm, oblate);
                        for (int c = 0; c < kQ; ++c)
                            dc5[c][row] = components(jump(basis()[c], nrm, oblate) - j0)[row];
                    }
                }
                if (pr.diagonalOnly) {
                    for (int row = 2; row < kQ; ++row) {
                        rowIsLocalDirichlet[row] = true;
                        rc[row] = qk[row];
                        for (int c = 0; c < kQ; ++c) dc5[c][row] = c == row ? 1.0 : 0.0;
                    }
                }
                for (int row = 0; row < kQ; ++row) r[kQ * k + row] = rc[row];
                if (!jac) continue;
                for (int row = 0; row < kQ; ++row) {
                    // All 25 local entries, zero or not: the sparsity pattern must
                    // not change between iterations.
                    for (int c = 0; c < kQ; ++c)
                        t.emplace_back(kQ * k + row, kQ * k + c, dc5[c][row]);
                    if (rowIsLocalDirichlet[row]) continue;
                    // Neighbour couplings: R_row gains coef * (q_nb)_row, or for
                    // the prolate static-wall combination row 2 q_yy + q_xx.
                    const bool combo = staticWall && !sphere && !oblate && row == 1;
                    for (int m = 0; m < nnb; ++m) {
                        const int kn = nbs[m].kn;
                        const double coef = nbs[m].coef;
                        for (int c = 0; c < kQ; ++c) {
                            double v = components(basis()[c])[row];
                            if (combo) {
                                const auto bc = components(basis()[c]);
                                v = 2.0 * bc[1] + bc[0];
                            }
                            if (v != 0.0) t.emplace_back(kQ * k + row, kQ * kn + c, coef * v);
                        }
                    }
                }
            }
        }
        if (jac) {
            jac->resize(nq, nq);
            jac->setFromTriplets(t.begin(), t.end());
        }
    };
    Vec qv = Vec::Zero(nq);
    if (pr.initialAlignment != InitialAlignment::Isotropic) {
        const int axis = pr.initialAlignment == InitialAlignment::X   ? 0
                         : pr.initialAlignment == InitialAlignment::Y ? 1
                                                                      : 2;
        Eigen::Vector3d d = Eigen::Vector3d::Zero();
        d[axis] = 1.0;
        const Mat3 seed = pr.seedOrder * (d * d.transpose() - Mat3::Identity() / 3.0);
        const std::array<double, kQ> c = components(seed);
        for (int k = 0; k < n; ++k)
            for (int m = 0; m < kQ; ++m) qv[kQ * k + m] = c[m];
    }
    if (!sphere) {
        const NewtonResult resQ = solveNonlinear(sysQ, qv, pr.maxIterations, pr.tolerance,
                                                 pr.initialPseudoTimeStep, "orientation (2.13)");
        s.iterationsQ = resQ.iterations;
        s.residualHistoryQ = resQ.history;
    }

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
    return s;
}

}  // namespace rime::granular
