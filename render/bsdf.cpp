#include "render/bsdf.h"

#include <cmath>

#include "core/error.h"
#include "render/sampling.h"

namespace rime::render {

void validateMaterial(const Material& m) {
    if (m.type == MaterialType::Diffuse) {
        for (double c : {m.albedo.r, m.albedo.g, m.albedo.b})
            if (!(c >= 0 && c <= 1)) throw InputError("diffuse material: albedo must be in [0, 1]");
    } else if (!(m.ior > 0) || !std::isfinite(m.ior)) {
        throw InputError("dielectric material: ior must be positive");
    } else if (m.type == MaterialType::SoapFilm &&
               (!(m.filmThickness >= 0) || !std::isfinite(m.filmThickness))) {
        throw InputError("soap film material: thickness must be >= 0");
    }
}

double fresnelDielectric(double cosI, double eta) {
    cosI = std::min(1.0, std::abs(cosI));
    const double sin2T = (1 - cosI * cosI) / (eta * eta);
    if (sin2T >= 1) return 1;
    const double cosT = std::sqrt(1 - sin2T);
    const double rs = (cosI - eta * cosT) / (cosI + eta * cosT);
    const double rp = (eta * cosI - cosT) / (eta * cosI + cosT);
    return 0.5 * (rs * rs + rp * rp);
}

bool isDeltaMaterial(const Material& m) { return m.type != MaterialType::Diffuse; }

Spectrum filmTransmittance(const Material& m, double cosTheta) {
    if (m.type != MaterialType::SoapFilm || !m.filmTable.values) return {};
    const Rgb t = m.filmTable.transmittance(m.filmThickness, cosTheta);
    return {t.r, t.g, t.b};
}

namespace {

// A free-standing film: reflection or straight-through transmission, both delta. The lobe is
// chosen in proportion to |R| and |T| summed over channels (RGB values can leave [0, 1]
// slightly where Rec.709's matching functions are negative; the weights stay unbiased as
// long as a lobe with a non-zero value has a non-zero probability).
bool sampleSoapFilm(const Material& m, const Vec3d& wo, const Vec3d& side, double cosO,
                    double uLobe, BsdfSample& out) {
    if (!m.filmTable.values) return false;  // RenderScene always builds it
    const Rgb r = m.filmTable.reflectance(m.filmThickness, cosO);
    const Rgb t = m.filmTable.transmittance(m.filmThickness, cosO);
    const double wr = std::abs(r.r) + std::abs(r.g) + std::abs(r.b);
    const double wt = std::abs(t.r) + std::abs(t.g) + std::abs(t.b);
    if (!(wr + wt > 0)) return false;
    const double pr = wr / (wr + wt);
    out.delta = true;
    out.radianceScale = 1;
    out.passThrough = false;
    if (uLobe < pr) {
        out.wi = side * (2 * cosO) - wo;
        out.pdf = pr;
        out.weight = Spectrum(r.r, r.g, r.b) * (1 / pr);
    } else {
        out.wi = -wo;
        out.pdf = 1 - pr;
        out.weight = Spectrum(t.r, t.g, t.b) * (1 / (1 - pr));
        out.passThrough = true;
    }
    return true;
}

}  // namespace

bool sampleBsdf(const Material& m, const Vec3d& wo, const Vec3d& n, double uLobe, double u1,
                double u2, BsdfSample& out) {
    const double cosO = dot(wo, n);
    if (cosO == 0) return false;
    const Vec3d side = cosO > 0 ? n : -n;  // normal on wo's side
    out = BsdfSample{};
    if (m.type == MaterialType::Diffuse) {
        const Vec3d local = cosineHemisphere(u1, u2);
        if (local.z <= 0) return false;
        out.wi = Frame(side).toWorld(local);
        out.pdf = local.z * kInvPi;
        out.weight = m.albedo;  // (Kd/π)·cos / (cos/π)
        out.delta = false;
        out.radianceScale = 1;
        out.passThrough = false;
        return true;
    }
    if (m.type == MaterialType::SoapFilm)
        return sampleSoapFilm(m, wo, side, std::abs(cosO), uLobe, out);
    // Smooth dielectric: choose reflection with probability F, so each lobe's weight is its
    // throughput without the Fresnel factor.
    const bool entering = cosO > 0;
    const double eta = entering ? m.ior : 1 / m.ior;  // n_t / n_i
    const double c = std::abs(cosO);
    const double f = fresnelDielectric(c, eta);
    out.delta = true;
    out.passThrough = false;
    if (uLobe < f) {
        out.wi = side * (2 * c) - wo;
        out.pdf = f;
        out.weight = Spectrum(1);
        out.radianceScale = 1;
        return true;
    }
    const double sin2T = (1 - c * c) / (eta * eta);
    const double cosT = std::sqrt(std::max(0.0, 1 - sin2T));
    out.wi = normalize(wo * (-1 / eta) + side * (c / eta - cosT));
    out.pdf = 1 - f;
    // Radiance is not invariant across a refracting interface: it scales with (n_i/n_t)²
    // (Veach 1997 §5.2), which is what keeps a closed glass object in a white furnace white.
    out.weight = Spectrum(1 / (eta * eta));
    out.radianceScale = 1 / (eta * eta);
    return true;
}

Spectrum evalBsdf(const Material& m, const Vec3d& wo, const Vec3d& wi, const Vec3d& n) {
    if (m.type != MaterialType::Diffuse) return {};
    if (dot(wo, n) * dot(wi, n) <= 0) return {};
    return m.albedo * kInvPi;
}

double pdfBsdf(const Material& m, const Vec3d& wo, const Vec3d& wi, const Vec3d& n) {
    if (m.type != MaterialType::Diffuse) return 0;
    const double co = dot(wo, n), ci = dot(wi, n);
    if (co * ci <= 0) return 0;
    return std::abs(ci) * kInvPi;
}

}  // namespace rime::render
