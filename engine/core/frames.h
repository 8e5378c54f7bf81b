// Frame ranges and per-frame file patterns, the conventions of render-farm
// tools: `--frames 1-240x2,300` and `name.####.exr` (as many digits as '#',
// also printf-style `%04d`).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace rime::core {

// Parses a comma-separated list of `A`, `A-B` or `A-BxS` (step S >= 1) into
// frame numbers, in the order written, duplicates removed (first kept).
// Frames may be negative: `-10--5`. Throws InputError whose message names
// the 1-based column of the offending item and what was expected.
std::vector<int> parseFrameRange(std::string_view spec);

// An output path with one frame placeholder.
class FramePattern {
public:
    // Accepts one run of '#' or one %d / %0Nd. Throws InputError for two
    // placeholders or a malformed printf spec.
    explicit FramePattern(std::string pattern);

    bool hasPlaceholder() const { return mPadding >= 0; }
    const std::string& pattern() const { return mPattern; }

    // The path for `frame`; zero-padded to the placeholder's width (the sign
    // of a negative frame comes before the padding: -007).
    std::string path(int frame) const;

    // Throws InputError if several frames would write to one file.
    void requireDistinct(const std::vector<int>& frames) const;

private:
    std::string mPattern;
    std::string mPrefix, mSuffix;
    int mPadding = -1;  // -1: no placeholder
};

}  // namespace rime::core
