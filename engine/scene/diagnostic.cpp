#include "scene/diagnostic.h"

namespace rime::scene {

std::string Diagnostic::toString() const {
    std::string s = location.toString() + ": error: ";
    if (!key.empty()) s += key + ": ";
    return s + message;
}

std::string formatDiagnostics(const std::vector<Diagnostic>& diagnostics) {
    std::string out;
    for (const Diagnostic& d : diagnostics) out += d.toString() + "\n";
    return out;
}

}  // namespace rime::scene
