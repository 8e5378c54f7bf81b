// rime check: validate a scene (and any --set overrides) without running it.
#include <cstdio>

#include "commands.h"
#include "exit_codes.h"
#include "options.h"
#include "scene_loading.h"

namespace rime::cli {

Runner addCheckCommand(CLI::App& root) {
    auto* cmd = root.add_subcommand("check", "Validate a scene file; exit 0 if valid, 2 if not");
    struct State {
        CommonOptions common;
        std::string scene;
    };
    auto s = std::make_shared<State>();
    cmd->add_option("scene", s->scene, "Scene file (.toml)")->required();
    addCommonOptions(*cmd, s->common);
    return [s]() -> int {
        applyCommonOptions(s->common);
        auto scene = loadSceneForCommand(s->scene, s->common);
        if (!scene) return kExitBadInput;
        if (!s->common.quiet) std::printf("%s: ok\n", s->scene.c_str());
        return kExitOk;
    };
}

}  // namespace rime::cli
