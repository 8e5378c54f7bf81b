// Key-value metadata attached to cache files and to the grids inside them
// (rime version, frame, time, seed, units...).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <variant>

namespace rime::io {

// The alternatives map one-to-one onto OpenVDB's bool, int32, int64, float,
// double and string metadata, so a value keeps its exact type through a
// write/read round trip (Houdini shows these types as they are).
// Note: MetaValue(12) is int32, MetaValue(int64_t{12}) int64, 1.5 double,
// 1.5f float; pass std::string for text.
using MetaValue = std::variant<bool, int32_t, int64_t, float, double, std::string>;

// Sorted by key, so writes are deterministic whatever the insertion order.
using MetaMap = std::map<std::string, MetaValue, std::less<>>;

// "bool", "int32", "int64", "float", "double" or "string" (OpenVDB's names).
const char* metaTypeName(const MetaValue& value);

// The value as text: shortest round-trip form for floats, "true"/"false",
// strings verbatim.
std::string metaValueToString(const MetaValue& value);

}  // namespace rime::io
