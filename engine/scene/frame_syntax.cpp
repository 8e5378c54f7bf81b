#include "scene/frame_syntax.h"

#include "core/error.h"
#include "core/frames.h"

namespace rime::scene {

std::optional<std::string> frameRangeSyntaxError(std::string_view text) {
    try {
        core::parseFrameRange(text);
        return std::nullopt;
    } catch (const InputError& e) {
        // The scene message already quotes the text; keep core's "column N: why".
        std::string why = e.what();
        const std::string lead = "frame range '" + std::string(text) + "', ";
        if (why.compare(0, lead.size(), lead) == 0) why.erase(0, lead.size());
        return why;
    }
}

}  // namespace rime::scene
