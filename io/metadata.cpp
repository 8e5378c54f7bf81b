#include "io/metadata.h"

#include <charconv>
#include <type_traits>

namespace rime::io {

namespace {

template <typename T>
std::string numberToString(T v) {
    // Shortest representation that reads back to the same value, so printed
    // metadata is exact and identical on every run.
    char buf[64];
    const auto res = std::to_chars(buf, buf + sizeof(buf), v);
    return std::string(buf, res.ptr);
}

}  // namespace

const char* metaTypeName(const MetaValue& value) {
    static constexpr const char* kNames[] = {"bool", "int32", "int64", "float", "double", "string"};
    static_assert(std::variant_size_v<MetaValue> == std::size(kNames));
    return kNames[value.index()];
}

std::string metaValueToString(const MetaValue& value) {
    return std::visit(
        [](const auto& v) -> std::string {
            using T = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<T, std::string>)
                return v;
            else if constexpr (std::is_same_v<T, bool>)
                return v ? "true" : "false";
            else
                return numberToString(v);
        },
        value);
}

}  // namespace rime::io
