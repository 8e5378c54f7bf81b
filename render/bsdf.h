// Materials and their BSDFs. A material is a small tagged value (no virtual calls, so a GPU
// port can keep it). Every BSDF is evaluated in world space around the unit geometric normal
// `n`, whose orientation is arbitrary: each lobe works out for itself which side `wo` is on,
// so surfaces are two-sided.
//
// Contract, shared with the future soap-film material (render/thin_film.h, Airy R and T):
//   sampleBsdf() picks a lobe and a direction wi and returns weight = f·|cos θi| / pdf;
//   delta lobes (mirror reflection, refraction, the film's straight-through transmission)
//   set `delta`, and then evalBsdf()/pdfBsdf() are 0 for them. The film will be two delta
//   lobes, reflect with probability ∝ R and pass with wi = −wo (no bending, no η² factor),
//   weights R/P(R) and T/P(T) per RGB channel, exactly the shape of the dielectric below.
//   MaterialType::SoapFilm implements it in the RGB mode (render/thin_film_rgb.h table).
#pragma once

#include "core/vec.h"
#include "render/spectrum.h"
#include "render/thin_film_rgb.h"

namespace rime::render {

using core::Vec3d;

enum class MaterialType { Diffuse, Dielectric, SoapFilm };

struct Material {
    MaterialType type = MaterialType::Diffuse;
    Spectrum albedo{0.5};  // Diffuse: reflectance Kd in [0, 1]
    double ior = 1.5;      // Dielectric: index inside relative to outside (ice 1.31);
                           // SoapFilm: the film's index (water 1.33), air on both sides
    double filmThickness = 0;  // SoapFilm: m
    // SoapFilm: the RGB reflectance table for `ior`; RenderScene builds and points it.
    ThinFilmRgbTableView filmTable;

    static Material diffuse(const Spectrum& kd) {
        Material m;
        m.albedo = kd;
        return m;
    }
    static Material dielectric(double n) {
        Material m;
        m.type = MaterialType::Dielectric;
        m.albedo = Spectrum(1);
        m.ior = n;
        return m;
    }
    static Material soapFilm(double thickness, double n = 1.33) {
        Material m;
        m.type = MaterialType::SoapFilm;
        m.albedo = Spectrum(1);
        m.ior = n;
        m.filmThickness = thickness;
        return m;
    }
};

// Throws InputError for albedo outside [0, 1], ior <= 0 or a film thickness < 0.
void validateMaterial(const Material& m);

struct BsdfSample {
    Vec3d wi;         // unit, pointing away from the surface
    Spectrum weight;  // f·|cos θi| / pdf
    double pdf = 0;   // solid-angle density (for delta lobes: the lobe's probability)
    bool delta = false;
    // Factor by which the lobe scales radiance besides reflectance (1/η² on refraction);
    // Russian roulette divides it out so that paths inside glass are not killed for it.
    double radianceScale = 1;
    // Straight-through transmission (wi = −wo, the film's T lobe): the integrator treats the
    // surface as a filter on the ray, not as a path vertex (see path_tracer.cpp).
    bool passThrough = false;
};

// Exact unpolarised Fresnel reflectance of a dielectric interface (average of |rs|² and
// |rp|²); cosI = cosine of incidence on the incident side (>= 0), eta = n_t / n_i.
// Returns 1 under total internal reflection.
double fresnelDielectric(double cosI, double eta);

bool isDeltaMaterial(const Material& m);

// Straight-through transmittance of a soap film at incidence cosine cosTheta (zero for other
// materials): what a shadow ray crossing the film keeps.
Spectrum filmTransmittance(const Material& m, double cosTheta);

// False when no direction could be sampled (absorbed).
bool sampleBsdf(const Material& m, const Vec3d& wo, const Vec3d& n, double uLobe, double u1,
                double u2, BsdfSample& out);
// f(wo, wi) without the cosine; zero for delta materials.
Spectrum evalBsdf(const Material& m, const Vec3d& wo, const Vec3d& wi, const Vec3d& n);
double pdfBsdf(const Material& m, const Vec3d& wo, const Vec3d& wi, const Vec3d& n);

}  // namespace rime::render
