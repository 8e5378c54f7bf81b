// 8-bit sRGB PNG previews of linear images (render previews, charts of
// fields). PNG is for people to look at; the data lives in EXR and VDB.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rime::io {

// Linear Rec.709 -> sRGB transfer function (IEC 61966-2-1), input clamped
// to [0, 1] first: out-of-gamut and over-range colours clip, they never wrap.
float linearToSrgb(float linear);

// Writes an 8-bit RGB (channels = 3) or RGBA (channels = 4) PNG from
// already-encoded bytes, row-major, top row first. Atomic (temp + rename).
void writePng(const std::string& path, int width, int height, int channels,
              const std::vector<uint8_t>& pixels);

// Encodes linear RGB floats (3 per pixel, top row first) with the sRGB curve
// after multiplying by 2^exposure, and writes an RGB PNG.
void writeSrgbPreview(const std::string& path, int width, int height,
                      const std::vector<float>& linearRgb, float exposure = 0.0f);

// Reads back an 8-bit RGB/RGBA PNG written by writePng (non-interlaced,
// filter type 0 only): for tests and tools. Throws IoError otherwise.
std::vector<uint8_t> readPng(const std::string& path, int& width, int& height, int& channels);

}  // namespace rime::io
