#include "render/thin_film.h"

#include <string>

#include "core/error.h"

namespace rime::render {
namespace {

void checkIndex(const char* what, double n) {
    if (!std::isfinite(n) || n <= 0) {
        throw InputError(std::string("thin film: ") + what +
                         " must be a finite refractive index > 0, got " + std::to_string(n));
    }
}

void checkQuery(double cosTheta, double thickness, double wavelength) {
    if (!std::isfinite(cosTheta) || std::fabs(cosTheta) > 1) {
        throw InputError("thin film: incidence cosine must lie in [-1, 1], got " +
                         std::to_string(cosTheta));
    }
    if (!std::isfinite(thickness) || thickness < 0) {
        throw InputError("thin film: thickness must be finite and >= 0 metres, got " +
                         std::to_string(thickness));
    }
    if (!std::isfinite(wavelength) || wavelength <= 0) {
        throw InputError("thin film: wavelength must be finite and > 0 metres, got " +
                         std::to_string(wavelength));
    }
}

}  // namespace

void checkThinFilm(const ThinFilm& film) {
    checkIndex("film index", film.filmIndex);
    checkIndex("outer index", film.outerIndex);
}

FilmResponse thinFilmResponse(const ThinFilm& film, double cosTheta, double thickness,
                              double wavelength) {
    checkThinFilm(film);
    checkQuery(cosTheta, thickness, wavelength);
    return thinFilmAiry(film, cosTheta, thickness, wavelength);
}

FilmResponse thinFilmStackResponse(double n1, double n2, double n3, double cosTheta,
                                   double thickness, double wavelength) {
    checkIndex("incident index", n1);
    checkIndex("film index", n2);
    checkIndex("exit index", n3);
    checkQuery(cosTheta, thickness, wavelength);
    return airySum(filmInterfaces(n1, n2, n3, cosTheta), thickness, wavelength);
}

}  // namespace rime::render
