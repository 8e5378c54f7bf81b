// VDB Points caches: round trips of every attribute kind, metadata, atomic
// and deterministic writes, errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <numeric>
#include <random>
#include <string>

#include "core/error.h"
#include "io/vdb.h"
#include "io_test_util.h"

namespace rime::io {
namespace {

namespace fs = std::filesystem;
using core::Vec3f;
using test::readBytes;
using test::scratchDir;

// n points in a 5 m box with every attribute kind; ids are a scrambled
// permutation so that id order, write order and voxel order all differ.
PointCache makePoints(size_t n, uint64_t seed = 1) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> pos(-2.0f, 3.0f), unit(-1.0f, 1.0f), pos01(0.0f, 1.0f);
    PointCache pc;
    pc.P.resize(n);
    for (Vec3f& p : pc.P) p = {pos(rng), pos(rng), pos(rng)};
    auto& v = pc.set<Vec3f>("v");
    auto& id = pc.set<int64_t>("id");
    auto& pscale = pc.set<float>("pscale");
    auto& thickness = pc.set<float>("thickness");
    auto& phase = pc.set<int32_t>("phase");
    std::vector<int64_t> perm(n);
    std::iota(perm.begin(), perm.end(), int64_t{0});
    std::shuffle(perm.begin(), perm.end(), rng);
    for (size_t i = 0; i < n; ++i) {
        v[i] = {unit(rng), unit(rng), 10.0f * unit(rng)};
        // Large ids check int64 survives (not squeezed through int32/float).
        id[i] = (int64_t{1} << 40) + 3 * perm[i];
        pscale[i] = 0.001f + 0.01f * pos01(rng);
        thickness[i] = 1e-7f * pos01(rng);
        phase[i] = static_cast<int32_t>(rng() % 3) - 1;
    }
    return pc;
}

void expectSamePoints(PointCache a, PointCache b, double voxelSize) {
    ASSERT_EQ(a.size(), b.size());
    sortPointsById(a);
    sortPointsById(b);
    // Positions are stored voxel-relative in float: allow a tiny fraction
    // of a voxel plus one float ulp at the position's magnitude.
    size_t exact = 0;
    for (size_t i = 0; i < a.size(); ++i) {
        for (int c = 0; c < 3; ++c) {
            const float tol = static_cast<float>(1e-6 * voxelSize) +
                              std::abs(a.P[i][c]) * 2 * std::numeric_limits<float>::epsilon();
            ASSERT_NEAR(a.P[i][c], b.P[i][c], tol) << "point " << i;
        }
        exact += a.P[i] == b.P[i];
    }
    EXPECT_GT(exact, a.size() * 9 / 10) << "most positions should round-trip exactly";
    ASSERT_EQ(a.attributes.size(), b.attributes.size());
    for (size_t k = 0; k < a.attributes.size(); ++k) {
        EXPECT_EQ(a.attributes[k].name, b.attributes[k].name);
        EXPECT_EQ(a.attributes[k].type(), b.attributes[k].type()) << a.attributes[k].name;
        EXPECT_TRUE(a.attributes[k].values == b.attributes[k].values) << a.attributes[k].name;
    }
}

TEST(VdbPoints, RoundTripAllAttributeKinds) {
    const fs::path dir = scratchDir();
    const PointCache pc = makePoints(120000);
    const std::string path = (dir / "points.vdb").string();
    writePointCache(path, pc);

    const PointCache back = readPointCache(path);
    EXPECT_EQ(back.name, "points");
    EXPECT_GT(back.voxelSize, 0.0);
    // Readers return voxel order, not write order.
    EXPECT_NE(back.P, pc.P);
    expectSamePoints(pc, back, back.voxelSize);
    // Attribute order is the write order.
    EXPECT_EQ(back.describeAttributes(),
              "P (vec3f), v (vec3f), id (int64), pscale (float), thickness (float), "
              "phase (int32)");
}

TEST(VdbPoints, GivenVoxelSizeIsKept) {
    const fs::path dir = scratchDir();
    PointCache pc = makePoints(2000);
    pc.voxelSize = 0.25;
    const std::string path = (dir / "p.vdb").string();
    writePointCache(path, pc);
    const PointCache back = readPointCache(path);
    EXPECT_DOUBLE_EQ(back.voxelSize, 0.25);
    expectSamePoints(pc, back, 0.25);
}

TEST(VdbPoints, UniformAttributeAndFarPoints) {
    // Uniform values are compacted by OpenVDB; points far from the origin
    // test index-space precision.
    const fs::path dir = scratchDir();
    PointCache pc;
    for (int i = 0; i < 500; ++i)
        pc.P.push_back({1000.0f + 0.01f * i, -500.0f, 250.0f + 0.003f * (i % 7)});
    pc.set<float>("pscale", std::vector<float>(500, 0.05f));
    auto& id = pc.set<int32_t>("id");
    std::iota(id.begin(), id.end(), 0);
    const std::string path = (dir / "p.vdb").string();
    writePointCache(path, pc);
    const PointCache back = readPointCache(path);
    expectSamePoints(pc, back, back.voxelSize);
}

TEST(VdbPoints, EmptyAndSinglePoint) {
    const fs::path dir = scratchDir();
    PointCache empty;
    empty.set<float>("pscale");
    writePointCache((dir / "empty.vdb").string(), empty);
    const PointCache e = readPointCache((dir / "empty.vdb").string());
    EXPECT_EQ(e.size(), 0u);

    PointCache one;
    one.P = {{0.5f, -0.25f, 2.0f}};
    one.set<int64_t>("id", {42});
    one.set<Vec3f>("v", {{1, 2, 3}});
    writePointCache((dir / "one.vdb").string(), one);
    const PointCache o = readPointCache((dir / "one.vdb").string());
    ASSERT_EQ(o.size(), 1u);
    EXPECT_NEAR(o.P[0].x, 0.5f, 1e-7f);
    EXPECT_NEAR(o.P[0].y, -0.25f, 1e-7f);
    EXPECT_NEAR(o.P[0].z, 2.0f, 1e-7f);
    EXPECT_EQ(o.get<int64_t>("id")[0], 42);
    EXPECT_EQ(o.get<Vec3f>("v")[0], (Vec3f{1, 2, 3}));
}

TEST(VdbPoints, MetadataRoundTrip) {
    const fs::path dir = scratchDir();
    PointCache pc = makePoints(100);
    pc.metadata["seed"] = int64_t{1234567890123};
    pc.metadata["creator"] = std::string("rime test");
    MetaMap fileMeta;
    fileMeta["frame"] = 12;
    fileMeta["time"] = 0.5;
    fileMeta["fps"] = 24.0f;
    fileMeta["seed"] = int64_t{-7};
    fileMeta["cached"] = true;
    fileMeta["scene"] = std::string("soap.toml");
    const std::string path = (dir / "meta.vdb").string();
    writePointCache(path, pc, fileMeta);

    const MetaMap back = readVdbFileMetadata(path);
    for (const auto& [k, v] : fileMeta) {
        ASSERT_TRUE(back.count(k)) << k;
        EXPECT_EQ(back.at(k), v) << k;
        EXPECT_STREQ(metaTypeName(back.at(k)), metaTypeName(v)) << k;
    }
    // Standard entries are added.
    EXPECT_EQ(back.at("units"), MetaValue(std::string("m")));
    EXPECT_TRUE(std::holds_alternative<std::string>(back.at("rime_version")));

    const PointCache p = readPointCache(path);
    EXPECT_EQ(p.metadata, pc.metadata);  // OpenVDB's own grid entries are hidden

    // A caller's units are not overwritten.
    fileMeta["units"] = std::string("cm");
    writePointCache(path, pc, fileMeta);
    EXPECT_EQ(readVdbFileMetadata(path).at("units"), MetaValue(std::string("cm")));
}

TEST(VdbPoints, ReservedGridMetadataIsRejected) {
    const fs::path dir = scratchDir();
    PointCache pc = makePoints(10);
    pc.metadata["class"] = std::string("fog volume");
    EXPECT_THROW(writePointCache((dir / "r.vdb").string(), pc), IoError);
    EXPECT_TRUE(test::listDir(dir).empty());
}

TEST(VdbPoints, AtomicWriteLeavesNoTemporaries) {
    const fs::path dir = scratchDir();
    const std::string path = (dir / "sub" / "cache.0001.vdb").string();
    writePointCache(path, makePoints(1000));  // creates the directory
    EXPECT_EQ(test::listDir(dir / "sub"), std::vector<std::string>{"cache.0001.vdb"});
}

TEST(VdbPoints, FailedWriteLeavesNoFileAndKeepsOldOne) {
    const fs::path dir = scratchDir();
    const std::string path = (dir / "cache.vdb").string();
    PointCache bad = makePoints(100);
    bad.get<float>("pscale").pop_back();  // one value short
    try {
        writePointCache(path, bad);
        FAIL() << "expected IoError";
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("pscale"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(test::listDir(dir).empty());

    // An earlier good file survives a failed rewrite untouched.
    writePointCache(path, makePoints(100));
    const std::string before = readBytes(path);
    PointCache nonFinite = makePoints(100);
    nonFinite.P[50].y = std::nanf("");
    EXPECT_THROW(writePointCache(path, nonFinite), IoError);
    EXPECT_EQ(readBytes(path), before);
    EXPECT_EQ(test::listDir(dir), std::vector<std::string>{"cache.vdb"});

    // Failure at the rename (the target is a directory): temp file removed.
    const fs::path blocked = dir / "blocked.vdb";
    fs::create_directories(blocked / "inside");
    EXPECT_THROW(writePointCache(blocked.string(), makePoints(100)), IoError);
    EXPECT_EQ(test::listDir(dir), (std::vector<std::string>{"blocked.vdb", "cache.vdb"}));
}

TEST(VdbPoints, SameInputGivesIdenticalBytes) {
    const fs::path dir = scratchDir();
    const PointCache pc = makePoints(50000, 7);
    MetaMap meta;
    meta["frame"] = 3;
    writePointCache((dir / "a.vdb").string(), pc, meta);
    writePointCache((dir / "b.vdb").string(), pc, meta);
    const std::string a = readBytes(dir / "a.vdb"), b = readBytes(dir / "b.vdb");
    ASSERT_GT(a.size(), 50000u * 12);
    EXPECT_TRUE(a == b) << "files differ";

    // Different content gives a different header UUID (bytes 21..56).
    meta["frame"] = 4;
    writePointCache((dir / "c.vdb").string(), pc, meta);
    const std::string c = readBytes(dir / "c.vdb");
    EXPECT_NE(a.substr(21, 36), c.substr(21, 36));
    EXPECT_EQ(c[21 + 14], '8');  // UUID version 8: derived, not random
}

TEST(VdbPoints, ReadErrorsNameThePath) {
    const fs::path dir = scratchDir();
    const auto expectIoError = [](const std::string& path, const std::string& fragment) {
        try {
            readPointCache(path);
            ADD_FAILURE() << "expected IoError for " << path;
        } catch (const IoError& e) {
            const std::string msg = e.what();
            EXPECT_NE(msg.find(path), std::string::npos) << msg;
            EXPECT_NE(msg.find(fragment), std::string::npos) << msg;
        }
    };
    expectIoError((dir / "missing.vdb").string(), "no such file");
    test::writeBytes(dir / "garbage.vdb", std::string(4096, 'x'));
    expectIoError((dir / "garbage.vdb").string(), "not a readable VDB file");
    test::writeBytes(dir / "empty.vdb", "");
    expectIoError((dir / "empty.vdb").string(), "not a readable VDB file");
    expectIoError(dir.string(), "directory");

    // A truncated cache (header intact, data cut off).
    const std::string good = (dir / "good.vdb").string();
    writePointCache(good, makePoints(20000));
    const std::string bytes = readBytes(good);
    test::writeBytes(dir / "truncated.vdb", bytes.substr(0, bytes.size() / 2));
    EXPECT_THROW(readPointCache((dir / "truncated.vdb").string()), IoError);

    // Asking for a grid that is not there lists what is.
    try {
        readPointCache(good, "particles");
        ADD_FAILURE() << "expected IoError";
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find("points (points)"), std::string::npos) << e.what();
    }
    EXPECT_THROW(readFloatGrid(good, "points"), IoError);  // wrong grid type
}

TEST(PointCache, LookupErrorsListAttributes) {
    PointCache pc = makePoints(3);
    try {
        (void)pc.get<float>("v");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("is vec3f, not float"), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("pscale (float)"), std::string::npos);
    }
    EXPECT_THROW((void)pc.get<float>("temperature"), InputError);
    EXPECT_THROW(pc.set<float>("P"), InputError);
    EXPECT_THROW(pc.set<float>("2d"), InputError);
    EXPECT_THROW(pc.set<float>("a b"), InputError);
    EXPECT_EQ(pc.findAs<float>("v"), nullptr);
    EXPECT_NE(pc.findAs<Vec3f>("v"), nullptr);

    // set() replaces in place, keeping the order.
    pc.set<float>("v");
    EXPECT_EQ(pc.attributes[0].name, "v");
    EXPECT_EQ(pc.attributes[0].type(), AttributeType::Float);
    EXPECT_TRUE(pc.remove("v"));
    EXPECT_FALSE(pc.has("v"));

    PointCache noId;
    noId.P.resize(2);
    EXPECT_THROW(sortPointsById(noId), InputError);
}

TEST(PointCache, SuggestedVoxelSize) {
    // 64^3 points on a 1 cm lattice: 8 per voxel means voxels of about 2 cm.
    PointCache lattice;
    for (int k = 0; k < 64; ++k)
        for (int j = 0; j < 64; ++j)
            for (int i = 0; i < 64; ++i) lattice.P.push_back({0.01f * i, 0.01f * j, 0.01f * k});
    const double vs = suggestPointVoxelSize(lattice.P, 8);
    EXPECT_GT(vs, 0.015);
    EXPECT_LT(vs, 0.03);
    EXPECT_EQ(vs, suggestPointVoxelSize(lattice.P, 8));
    // Two clusters far apart: voxels sized to the clusters, not the gap.
    PointCache clusters = makePoints(20000);
    for (size_t i = 0; i < clusters.size(); ++i)
        clusters.P[i] = clusters.P[i] * 0.01f + Vec3f{i % 2 ? 100.0f : 0.0f, 0, 0};
    EXPECT_LT(suggestPointVoxelSize(clusters.P, 8), 0.01);
    // Degenerate input gets OpenVDB's default.
    EXPECT_EQ(suggestPointVoxelSize({}, 8), 0.1);
    EXPECT_EQ(suggestPointVoxelSize({{1, 2, 3}, {1, 2, 3}}, 8), 0.1);
    // A flat sheet still gets a sensible size.
    PointCache sheet;
    for (int j = 0; j < 100; ++j)
        for (int i = 0; i < 100; ++i) sheet.P.push_back({0.01f * i, 0.01f * j, 0.0f});
    EXPECT_GT(suggestPointVoxelSize(sheet.P, 8), 0.01);
    EXPECT_LT(suggestPointVoxelSize(sheet.P, 8), 0.05);
}

TEST(PointCache, SortByIdPermutesEverything) {
    PointCache pc;
    pc.P = {{3, 0, 0}, {1, 0, 0}, {2, 0, 0}};
    pc.set<int32_t>("id", {30, 10, 20});
    pc.set<float>("f", {3.0f, 1.0f, 2.0f});
    sortPointsById(pc);
    EXPECT_EQ(pc.P[0].x, 1.0f);
    EXPECT_EQ(pc.P[2].x, 3.0f);
    EXPECT_EQ(pc.get<int32_t>("id"), (std::vector<int32_t>{10, 20, 30}));
    EXPECT_EQ(pc.get<float>("f"), (std::vector<float>{1, 2, 3}));
}

}  // namespace
}  // namespace rime::io
