// Loading rime scenes: every kind of error with its exact text and
// position, all errors at once, defaults, locations, and the files in scenes/.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/error.h"
#include "scene/scene.h"
#include "scene_test_util.h"

namespace {

using namespace rime::scene;
using rime::scene::testing::messages;
using rime::scene::testing::sourcePath;
using Lines = std::vector<std::string>;

LoadResult load(const std::string& text) { return loadSceneFromString(text, "x.toml"); }

// The one diagnostic of loading `text`; fails the test if there isn't exactly one.
std::string onlyError(const std::string& text) {
    const LoadResult r = load(text);
    EXPECT_EQ(r.diagnostics.size(), 1u) << formatDiagnostics(r.diagnostics);
    EXPECT_FALSE(r.scene.has_value());
    return r.diagnostics.empty() ? "" : r.diagnostics[0].toString();
}

TEST(LoadScene, EmptyFileGivesAllDefaults) {
    const LoadResult r = load("");
    ASSERT_TRUE(r.ok()) << formatDiagnostics(r.diagnostics);
    const Scene& s = *r.scene;
    EXPECT_EQ(s.getInt("version"), 1);
    EXPECT_EQ(s.getString("scene.name"), "untitled");
    EXPECT_EQ(s.getInt("scene.seed"), 0);
    EXPECT_EQ(s.getFloat("scene.frame_rate"), 24.0);
    EXPECT_EQ(s.getString("scene.frames"), "1-1");
    EXPECT_EQ(s.getString("scene.device"), "cpu");
    EXPECT_EQ(s.getString("scatter.shape"), "sphere");
    EXPECT_EQ(s.getInt("scatter.count"), 100000);
    EXPECT_EQ(s.getFloat("scatter.size"), 0.05);
    EXPECT_EQ(s.getVec3("scatter.center"), (rime::core::Vec3d{0, 0, 0}));
    EXPECT_EQ(s.getFloat("scatter.jitter"), 0.0);
    EXPECT_EQ(s.getFloat("scatter.spin"), 0.25);
    EXPECT_EQ(s.getFloat("neighbours.radius"), 0.005);
    EXPECT_EQ(s.getString("output.points"), "out/points.####.vdb");
    EXPECT_EQ(s.getString("output.volumes"), "");
    EXPECT_EQ(s.getFloat("output.voxel_size"), 0.002);
    EXPECT_TRUE(s.isDefault("scatter.count"));
    EXPECT_EQ(s.location("scatter.count").toString(), "x.toml");
    EXPECT_EQ(s.sourceName(), "x.toml");
    EXPECT_EQ(s.keys().size(), 136u);  // every defaulted key of every section, tables included
}

TEST(LoadScene, ValuesKeepTheirTypesAndLocations) {
    const LoadResult r = load(
        "version = 1\n"
        "[scene]\n"
        "name = \"swirl\"\n"
        "frames = \"1-240x2,300\"\n"
        "[scatter]\n"
        "shape = \"box\"\n"
        "size = 2          # an integer where a float is expected\n"
        "center = [1, -2.5, 3]\n");
    ASSERT_TRUE(r.ok()) << formatDiagnostics(r.diagnostics);
    const Scene& s = *r.scene;
    EXPECT_EQ(s.getString("scene.name"), "swirl");
    EXPECT_EQ(s.getString("scene.frames"), "1-240x2,300");
    EXPECT_EQ(s.getString("scatter.shape"), "box");
    EXPECT_EQ(s.getFloat("scatter.size"), 2.0);
    EXPECT_EQ(s.getVec3("scatter.center"), (rime::core::Vec3d{1, -2.5, 3}));
    EXPECT_FALSE(s.isDefault("scatter.size"));
    EXPECT_EQ(s.location("scatter.size").toString(), "x.toml:7:8");
    EXPECT_EQ(s.location("scene.name").toString(), "x.toml:3:8");
    EXPECT_EQ(s.location("scatter").toString(), "x.toml:5:1");
    EXPECT_EQ(s.location("neighbours").toString(), "x.toml");  // absent: no line
    EXPECT_EQ(s.location("").toString(), "x.toml:1:1");
}

TEST(LoadScene, GettersRejectUndeclaredKeysAndWrongTypes) {
    const LoadResult r = load("");
    ASSERT_TRUE(r.ok());
    EXPECT_TRUE(r.scene->contains("scatter.count"));
    EXPECT_FALSE(r.scene->contains("scatter"));  // a table, not a key
    EXPECT_FALSE(r.scene->contains("scatter.cuont"));
    EXPECT_EQ(std::get<int64_t>(r.scene->value("scatter.count")), 100000);
    EXPECT_THROW(r.scene->getInt("scatter.cuont"), rime::Error);
    EXPECT_THROW(r.scene->getFloat("scatter.count"), rime::Error);
    EXPECT_THROW(r.scene->getString("scatter.size"), rime::Error);
    try {
        r.scene->getFloat("scatter.count");
    } catch (const rime::Error& e) {
        EXPECT_STREQ(e.what(), "scene: 'scatter.count' holds an int, not a float");
    }
}

TEST(LoadScene, UnknownKeySuggestsASibling) {
    EXPECT_EQ(onlyError("[scatter]\ncuont = 5\n"),
              "x.toml:2:1: error: scatter.cuont: unknown key; did you mean 'scatter.count'?");
    EXPECT_EQ(onlyError("[scene]\nframe_rat = 30\n"),
              "x.toml:2:1: error: scene.frame_rat: unknown key; did you mean 'scene.frame_rate'?");
    EXPECT_EQ(onlyError("verison = 1\n"),
              "x.toml:1:1: error: verison: unknown key; did you mean 'version'?");
}

TEST(LoadScene, UnknownKeySuggestsTheSameNameInAnotherSection) {
    EXPECT_EQ(onlyError("[scene]\ncount = 5\n"),
              "x.toml:2:1: error: scene.count: unknown key; did you mean 'scatter.count'?");
    EXPECT_EQ(onlyError("radius = 0.1\n"),
              "x.toml:1:1: error: radius: unknown key; did you mean 'neighbours.radius'?");
}

TEST(LoadScene, UnknownKeyWithoutSuggestionListsTheValidKeys) {
    EXPECT_EQ(onlyError("[scatter]\nbanana = 1\n"),
              "x.toml:2:1: error: scatter.banana: unknown key; valid keys here: shape, count, "
              "size, center, jitter, spin");
}

TEST(LoadScene, UnknownSectionIsOneError) {
    EXPECT_EQ(onlyError("[scater]\ncount = 5\nsize = 1\n"),
              "x.toml:1:2: error: scater: unknown key; did you mean 'scatter'?");
    EXPECT_EQ(onlyError("scater.count = 5\n"),
              "x.toml:1:1: error: scater: unknown key; did you mean 'scatter'?");
}

TEST(LoadScene, WrongTypes) {
    EXPECT_EQ(onlyError("[scatter]\ncount = \"many\"\n"),
              "x.toml:2:9: error: scatter.count: expected an integer in [1, 100000000], found a "
              "string (\"many\")");
    EXPECT_EQ(onlyError("[scatter]\ncount = 1e5\n"),
              "x.toml:2:9: error: scatter.count: expected an integer in [1, 100000000], found a "
              "float (1e5)");
    EXPECT_EQ(onlyError("[scatter]\nsize = true\n"),
              "x.toml:2:8: error: scatter.size: expected a float in (0, 1e3] m, found a boolean "
              "(true)");
    EXPECT_EQ(onlyError("[scene]\nname = 7\n"),
              "x.toml:2:8: error: scene.name: expected a string, found an integer (7)");
    EXPECT_EQ(onlyError("[scene]\nframes = 24\n"),
              "x.toml:2:10: error: scene.frames: expected a frame range such as \"1-240x2,300\", "
              "found an integer (24)");
    EXPECT_EQ(onlyError("[output]\npoints = [\"a\"]\n"),
              "x.toml:2:10: error: output.points: expected a path string, found an array of 1 "
              "value");
    EXPECT_EQ(onlyError("[scene]\nname = 1979-05-27\n"),
              "x.toml:2:8: error: scene.name: expected a string, found a date");
    EXPECT_EQ(onlyError("[scatter]\nshape = { kind = \"box\" }\n"),
              "x.toml:2:9: error: scatter.shape: expected one of \"sphere\", \"box\", \"plane\", "
              "found a table");
}

TEST(LoadScene, WrongVec3Shapes) {
    EXPECT_EQ(onlyError("[scatter]\ncenter = [1, 2]\n"),
              "x.toml:2:10: error: scatter.center: expected an array of 3 floats [x, y, z] in m, "
              "found an array of 2 values");
    EXPECT_EQ(onlyError("[scatter]\ncenter = [1, \"a\", 3]\n"),
              "x.toml:2:10: error: scatter.center: expected an array of 3 floats [x, y, z] in m, "
              "found an array containing a string (\"a\")");
    EXPECT_EQ(onlyError("[scatter]\ncenter = []\n"),
              "x.toml:2:10: error: scatter.center: expected an array of 3 floats [x, y, z] in m, "
              "found an empty array");
    EXPECT_EQ(onlyError("[scatter]\ncenter = \"origin\"\n"),
              "x.toml:2:10: error: scatter.center: expected an array of 3 floats [x, y, z] in m, "
              "found a string (\"origin\")");
    EXPECT_EQ(onlyError("[scatter]\ncenter = [0, nan, 0]\n"),
              "x.toml:2:10: error: scatter.center: expected finite numbers, found [0, nan, 0]");
}

TEST(LoadScene, OutOfRange) {
    EXPECT_EQ(onlyError("[scatter]\nsize = -2\n"),
              "x.toml:2:8: error: scatter.size: expected a float in (0, 1e3] m, found -2");
    EXPECT_EQ(onlyError("[scatter]\nsize = 0\n"),
              "x.toml:2:8: error: scatter.size: expected a float in (0, 1e3] m, found 0");
    EXPECT_EQ(onlyError("[scatter]\nsize = inf\n"),
              "x.toml:2:8: error: scatter.size: expected a float in (0, 1e3] m, found inf");
    EXPECT_EQ(onlyError("[scatter]\ncount = 0\n"),
              "x.toml:2:9: error: scatter.count: expected an integer in [1, 100000000], found 0");
    EXPECT_EQ(onlyError("[scene]\nseed = -1\n"),
              "x.toml:2:8: error: scene.seed: expected an integer in [0, 2^63-1], found -1");
    // Beyond 2^53, where toml++ would not hand out the integer as a double.
    EXPECT_EQ(onlyError("[scatter]\nsize = 10000000000000000\n"),
              "x.toml:2:8: error: scatter.size: expected a float in (0, 1e3] m, found 1e16");
    const LoadResult big = load("[scatter]\ncenter = [0, 10000000000000001, 0]\n");
    ASSERT_TRUE(big.ok()) << formatDiagnostics(big.diagnostics);
    EXPECT_EQ(big.scene->getVec3("scatter.center").y, 1e16);
    EXPECT_EQ(onlyError("[scatter]\nspin = -1000.5\n"),
              "x.toml:2:8: error: scatter.spin: expected a float in [-1e3, 1e3] rev/s, found "
              "-1000.5");
}

TEST(LoadScene, BadEnumValueSuggestsAChoice) {
    EXPECT_EQ(onlyError("[scatter]\nshape = \"spere\"\n"),
              "x.toml:2:9: error: scatter.shape: expected one of \"sphere\", \"box\", \"plane\", "
              "found \"spere\"; did you mean \"sphere\"?");
    EXPECT_EQ(onlyError("[scene]\ndevice = \"gpu\"\n"),
              "x.toml:2:10: error: scene.device: expected one of \"cpu\", \"cuda\", found \"gpu\"");
}

TEST(LoadScene, BadFrameRange) {
    EXPECT_EQ(onlyError("[scene]\nframes = \"1-10,20-5\"\n"),
              "x.toml:2:10: error: scene.frames: expected a frame range such as \"1-240x2,300\", "
              "found \"1-10,20-5\" (column 6: range 20-5 ends before it starts)");
}

TEST(LoadScene, SectionThatIsNotATable) {
    EXPECT_EQ(onlyError("scatter = 3\n"),
              "x.toml:1:11: error: scatter: expected a table ([scatter]), found an integer (3)");
}

TEST(LoadScene, TomlSyntaxErrors) {
    EXPECT_EQ(onlyError("[scatter]\ncount = \n"),
              "x.toml:2:9: error: TOML syntax error: expected value, saw '\\n'");
    EXPECT_EQ(onlyError("[scatter]\ncount = 1\ncount = 2\n"),
              "x.toml:3:9: error: TOML syntax error: cannot redefine existing integer 'count'");
    EXPECT_EQ(onlyError("[scatter\n"),
              "x.toml:1:9: error: TOML syntax error: expected ']', saw '\\n'");
}

TEST(LoadScene, NewerVersionIsTheOnlyError) {
    // Keys a newer format added would be unknown here; the version explains them.
    EXPECT_EQ(onlyError("version = 2\n[film]\nthickness = 1e-6\n"),
              "x.toml:1:11: error: version: expected an integer in [1, 1], found 2; this rime "
              "reads scene format version 1 and older; a newer file needs a newer rime");
    const LoadResult old = load("version = 0\n[scater]\n");
    EXPECT_EQ(messages(old),
              (Lines{"x.toml:1:11: error: version: expected an integer in [1, 1], found 0; this "
                     "rime reads scene format version 1 and older; a newer file needs a newer "
                     "rime",
                     "x.toml:2:2: error: scater: unknown key; did you mean 'scatter'?"}));
}

TEST(LoadScene, ReportsAllErrorsInFileOrder) {
    const LoadResult r = load(
        "[scatter]\n"
        "size = -2\n"
        "count = \"many\"\n"
        "[neighbours]\n"
        "raduis = 1\n"
        "[output]\n"
        "voxel_size = 0\n"
        "volume = \"v.vdb\"\n");
    EXPECT_FALSE(r.scene.has_value());
    EXPECT_EQ(messages(r),
              (Lines{
                  "x.toml:2:8: error: scatter.size: expected a float in (0, 1e3] m, found -2",
                  "x.toml:3:9: error: scatter.count: expected an integer in [1, 100000000], "
                  "found a string (\"many\")",
                  "x.toml:5:1: error: neighbours.raduis: unknown key; did you mean "
                  "'neighbours.radius'?",
                  "x.toml:7:14: error: output.voxel_size: expected a float in (0, 1e3] m, found 0",
                  "x.toml:8:1: error: output.volume: unknown key; did you mean 'output.volumes'?",
              }));
}

TEST(LoadSceneFiles, BadThreeErrorsHasExactlyThree) {
    const std::string path = sourcePath("scenes/tests/bad_three_errors.toml");
    const LoadResult r = loadScene(path);
    EXPECT_EQ(messages(r),
              (Lines{
                  path + ":9:1: error: scatter.cuont: unknown key; did you mean 'scatter.count'?",
                  path + ":10:8: error: scatter.size: expected a float in (0, 1e3] m, found a "
                         "string (\"big\")",
                  path + ":11:10: error: scatter.jitter: expected a float in [0, 1e3] m, found "
                         "-0.1",
              }));
}

TEST(LoadSceneFiles, ShippedScenesAreValid) {
    const LoadResult minimal = loadScene(sourcePath("scenes/tests/valid_minimal.toml"));
    ASSERT_TRUE(minimal.ok()) << formatDiagnostics(minimal.diagnostics);
    EXPECT_EQ(minimal.scene->getInt("scatter.count"), 100000);

    const LoadResult def = loadScene(sourcePath("scenes/default.toml"));
    ASSERT_TRUE(def.ok()) << formatDiagnostics(def.diagnostics);
    const Scene& s = *def.scene;
    EXPECT_EQ(s.getString("scatter.shape"), "sphere");
    EXPECT_EQ(s.getInt("scatter.count"), 200000);
    EXPECT_EQ(s.getString("scene.frames"), "1-24");
    EXPECT_EQ(s.getString("output.points"), "out/default/points.####.vdb");
    EXPECT_EQ(s.getString("output.volumes"), "out/default/volume.####.vdb");
    EXPECT_FALSE(s.isDefault("output.volumes"));
}

TEST(LoadSceneFiles, UnreadableFileThrowsIoError) {
    EXPECT_THROW(loadScene(sourcePath("scenes/tests/no_such_file.toml")), rime::IoError);
    EXPECT_THROW(loadScene(sourcePath("scenes/tests")), rime::IoError);
}

TEST(LoadSceneFiles, OrThrowCarriesEveryDiagnostic) {
    const std::string path = sourcePath("scenes/tests/bad_three_errors.toml");
    try {
        loadSceneOrThrow(path);
        FAIL() << "expected rime::InputError";
    } catch (const rime::InputError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find(path + ":9:1: error: scatter.cuont"), std::string::npos) << what;
        EXPECT_NE(what.find(path + ":10:8: error: scatter.size"), std::string::npos) << what;
        EXPECT_NE(what.find(path + ":11:10: error: scatter.jitter"), std::string::npos) << what;
    }
    EXPECT_EQ(loadSceneOrThrow(sourcePath("scenes/default.toml")).getInt("scatter.count"), 200000);
}

Diagnostic diag(const std::string& file, int line, int column, const std::string& key,
                const std::string& message) {
    Diagnostic d;
    d.location.file = file;
    d.location.line = line;
    d.location.column = column;
    d.key = key;
    d.message = message;
    return d;
}

TEST(Diagnostic, FormatsWithAndWithoutKeyAndLine) {
    EXPECT_EQ(diag("a.toml", 3, 4, "k.x", "bad").toString(), "a.toml:3:4: error: k.x: bad");
    EXPECT_EQ(diag("a.toml", 3, 4, "", "bad").toString(), "a.toml:3:4: error: bad");
    EXPECT_EQ(diag("--set k=v", 0, 0, "k", "bad").toString(), "--set k=v: error: k: bad");
    EXPECT_EQ(formatDiagnostics({diag("a", 1, 1, "", "x"), diag("b", 2, 2, "", "y")}),
              "a:1:1: error: x\nb:2:2: error: y\n");
}

TEST(Table, DiagnosticPointsAtTheValue) {
    const LoadResult r = load("[neighbours]\nradius = 0.1\n");
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r.scene->diagnostic("neighbours.radius", "larger than the shape").toString(),
              "x.toml:2:10: error: neighbours.radius: larger than the shape");
}

}  // namespace
