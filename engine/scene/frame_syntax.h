// Frame-range check at load time, so a bad `frames` string is reported with
// its file location before any work starts. The grammar is core's
// (core/frames.h): the scene keeps the text, and the job expands it.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace rime::scene {

// Why `text` is not a frame range ("1-240x2,300"), or nullopt if it is one.
std::optional<std::string> frameRangeSyntaxError(std::string_view text);

}  // namespace rime::scene
