// One problem found in a scene: where, which key, what was wrong. Loading
// collects all of them rather than stopping at the first, so one run of
// `rime check` shows everything to fix.
#pragma once

#include <string>
#include <vector>

#include "core/error.h"

namespace rime::scene {

struct Diagnostic {
    // In the file (line/column 1-based), or a command-line origin such as
    // "--set scatter.count=abc" with line 0, which prints without numbers.
    FileLoc location;
    std::string key;      // dotted path, e.g. "scatter.count"; empty for TOML syntax errors
    std::string message;  // what was expected and what was found

    // "file:line:col: error: key: message" (no "key: " when key is empty).
    std::string toString() const;
};

// Each diagnostic's toString() on its own line, each line ending in '\n'.
std::string formatDiagnostics(const std::vector<Diagnostic>& diagnostics);

}  // namespace rime::scene
