// OpenEXR images: one single-part, scanline, multichannel file per frame, the
// form Nuke, Houdini and Blender read directly. Channels are named
// `layer.R` style (beauty unnamed: R, G, B, A); values are 32-bit float and
// compression is lossless. Header attributes carry the metadata. OpenEXR is
// included by io/exr_image.cpp only.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "io/metadata.h"

namespace rime::io {

enum class ExrCompression { None, Zip, Piz };

const char* exrCompressionName(ExrCompression c);
// "none", "zip" or "piz"; throws InputError naming the accepted values.
ExrCompression parseExrCompression(std::string_view text);

struct ExrChannel {
    std::string name;           // e.g. "R", "albedo.G", "N.X", "Z"
    std::vector<float> values;  // width*height, row-major, top row first
};

struct ExrImage {
    int width = 0;
    int height = 0;
    std::vector<ExrChannel> channels;  // any order (EXR stores them sorted by name)
    MetaMap metadata;                  // header attributes (see writeExr for types)
    ExrCompression compression = ExrCompression::Zip;

    const ExrChannel* find(std::string_view name) const;
    // Adds a zero-filled channel, or returns the existing one.
    ExrChannel& channel(std::string_view name);
    // Throws InputError if sizes are inconsistent or names invalid/duplicated.
    void validate() const;
};

// Writes atomically (temporary name, then rename). Metadata types: string,
// float and double keep their types; bool and int32 become int attributes;
// int64 becomes an int attribute when it fits, a double otherwise (exact to
// 2^53). Names clashing with EXR's required attributes are an InputError.
void writeExr(const std::string& path, const ExrImage& image);

// Reads every channel as float (half and uint channels are converted) and
// the string/int/float/double header attributes. Throws IoError.
ExrImage readExr(const std::string& path);

// For `rime info`: size, compression, channels with their pixel types, and
// the header attributes.
std::string describeExrFile(const std::string& path);

// True when `path` is a complete, readable EXR (used to skip frames that
// already exist): every pixel is decoded. Never throws.
bool isCompleteExr(const std::string& path);

}  // namespace rime::io
