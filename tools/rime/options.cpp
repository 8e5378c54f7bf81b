#include "options.h"

#include "core/log.h"
#include "core/parallel.h"
#include "core/progress.h"

namespace rime::cli {

void addCommonOptions(CLI::App& app, CommonOptions& o) {
    app.add_option("--threads", o.threads, "CPU threads (0 = all cores)")
        ->check(CLI::Range(0, 4096))
        ->group("Common");
    app.add_option("--device", o.device, "Run on 'cpu' or 'cuda' (overrides scene.device)")
        ->check(CLI::IsMember({"cpu", "cuda"}))
        ->group("Common");
    app.add_option("--seed", o.seed, "Random seed (overrides scene.seed)")->group("Common");
    app.add_option("--frames", o.frames, "Frames, e.g. 1-240x2,300 (overrides scene.frames)")
        ->group("Common");
    app.add_flag("-q,--quiet", o.quiet, "No progress output; warnings and errors only")
        ->group("Common");
    app.add_option("--log-level", o.logLevel, "error, warning, info, verbose or debug")
        ->check(CLI::IsMember({"error", "warning", "warn", "info", "verbose", "debug"}))
        ->group("Common");
    app.add_option("--set", o.sets, "Override a scene value: --set key.path=value (repeatable)")
        ->group("Common")
        ->take_all();
}

void applyCommonOptions(const CommonOptions& o) {
    core::setThreadCount(o.threads);
    core::setLogLevel(core::parseLogLevel(o.logLevel));
    if (o.quiet) {
        core::ProgressReporter::setMode(core::ProgressReporter::Mode::Off);
        if (core::logLevel() > core::LogLevel::Warning) core::setLogLevel(core::LogLevel::Warning);
    }
}

std::vector<std::string> sceneOverrides(const CommonOptions& o) {
    std::vector<std::string> out = o.sets;
    if (o.device) out.push_back("scene.device=" + *o.device);
    if (o.seed) out.push_back("scene.seed=" + std::to_string(*o.seed));
    if (o.frames) out.push_back("scene.frames=\"" + *o.frames + "\"");
    return out;
}

}  // namespace rime::cli
