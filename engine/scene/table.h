// Validated scene values with typed access by dotted key path. A Table only
// comes out of the loader, so every key the schema declares is present
// (explicitly set or defaulted) with the declared type, and every value
// remembers where it was set, for later errors that point at the file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "core/error.h"
#include "core/vec.h"
#include "scene/diagnostic.h"

namespace rime::scene {

class Table;
class Scene;

namespace detail {
struct TableWriter;
}

// The alternative is fixed by the key's schema kind: bool, int64_t (int),
// double (float; integers written for floats are converted), std::string
// (string, enum, path, frame range), Vec3d (vec3), std::vector<Table>
// (array of tables).
using Value = std::variant<bool, int64_t, double, std::string, core::Vec3d, std::vector<Table>>;

struct Entry {
    Value value;
    FileLoc location;  // where it was set; a default has the file and no line
    bool isDefault = false;
};

class Table {
public:
    // Typed getters. `key` is the dotted path relative to this table
    // ("scatter.count"); asking for an undeclared key or the wrong type is a
    // programming error and throws rime::Error.
    bool getBool(std::string_view key) const;
    int64_t getInt(std::string_view key) const;
    double getFloat(std::string_view key) const;
    const std::string& getString(std::string_view key) const;  // also enum, path, frames
    core::Vec3d getVec3(std::string_view key) const;
    const std::vector<Table>& getTables(std::string_view key) const;
    const Value& value(std::string_view key) const;

    // Where a value, or a table ("scatter"; "" for this table), was set.
    // Defaults and absent tables give the file with no line number;
    // overrides give "--set key=value".
    FileLoc location(std::string_view key) const;

    bool contains(std::string_view key) const;
    bool isDefault(std::string_view key) const;

    // Every leaf key, in schema declaration order.
    std::vector<std::string> keys() const;

    // How this table's keys appear in messages: "" for the scene,
    // "lights[2]." for an element of an array of tables.
    const std::string& pathPrefix() const { return mPrefix; }

    // An error about a loaded value in the standard form, for checks that
    // span several keys and so cannot live in the schema.
    Diagnostic diagnostic(std::string_view key, std::string message) const;

private:
    friend struct detail::TableWriter;
    const Entry& entry(std::string_view key) const;
    template <typename T>
    const T& typed(std::string_view key, const char* typeName) const;

    std::vector<std::pair<std::string, Entry>> mEntries;  // declaration order
    std::map<std::string, std::size_t, std::less<>> mIndex;
    std::map<std::string, FileLoc, std::less<>> mTableLocations;
    std::string mPrefix;
};

namespace detail {

// The loader's write access; not for other callers.
struct TableWriter {
    static void set(Table& t, const std::string& key, Entry e);
    static void setTableLocation(Table& t, const std::string& key, FileLoc loc);
    static void setPrefix(Table& t, std::string prefix);
    static void setSourceName(Scene& s, std::string name);
};

}  // namespace detail

}  // namespace rime::scene
