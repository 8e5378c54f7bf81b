// Compiled by nvcc in CUDA builds (every dendrite/*.cpp is an XPU source).
#include "dendrite/params.h"

#include "core/error.h"

namespace rime::dendrite {

void validateModel(const Physics& p, double safety, int guardInterval, const std::string& who) {
    auto fail = [&](const std::string& what) { throw InputError(who + ": " + what); };
    if (p.j < 1 || p.j > 32) fail("j must be in [1, 32]");
    if (!(p.mZeta > 0)) fail("M_zeta must be positive");
    if (!(p.a >= 0) || !(p.mOri >= 0)) fail("a and M_ori must be >= 0");
    if (!(p.epsBar > 0)) fail("eps_bar must be positive");
    if (!(p.alpha > 0 && p.alpha < 1)) fail("alpha must be in (0, 1)");
    if (!(p.beta > 0)) fail("beta must be positive");
    if (!(safety > 0 && safety <= 1)) fail("safety must be in (0, 1]");
    if (guardInterval < 1) fail("guard interval must be >= 1");
}

}  // namespace rime::dendrite
