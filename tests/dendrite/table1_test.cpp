// Table 1's trends (Liu et al. 2025 supplement §2) as measured assertions on the grid solver,
// at the scaling of table1.h. Each parameter changes alone from the base; shapes are compared
// when the tip first reaches the same radius (30 cells). Margins: docs/dendrite.md, measured
// over seeds 1–3; each assertion keeps well under half the smallest measured gap.
#include <gtest/gtest.h>

#include <map>
#include <string>

#include "table1.h"

namespace {

using namespace rime::dendrite;

constexpr double kTipRadius = 0.2;  // m: 30 cells of the 96² grid (half-width 48)
// Required gaps (measured gaps: docs/dendrite.md).
constexpr double kBranchinessGapK = 0.4;
constexpr double kBranchinessGapA = 0.7;
constexpr double kScoreGap = 0.05;

// One run per (variant, seed), shared by the tests.
const table1::Metrics& measured(const std::string& variant, uint64_t seed) {
    static std::map<std::pair<std::string, uint64_t>, table1::Metrics> cache;
    const auto key = std::make_pair(variant, seed);
    auto it = cache.find(key);
    if (it != cache.end()) return it->second;
    GridSetup s = table1::setup(96, seed);
    Physics& p = s.physics;
    if (variant == "M_zeta 80") p.mZeta = 80;
    else if (variant == "K 4.35") p.K = 4.35;
    else if (variant == "a 0.0006") p.a = 0.0006;
    else if (variant == "M_ori 2500") p.mOri = 2500;
    else if (variant != "base") ADD_FAILURE() << "unknown variant " << variant;
    return cache.emplace(key, table1::run(s, kTipRadius, variant.c_str())).first->second;
}

TEST(Table1Trends, HigherPhaseMobilityGrowsFaster) {
    const auto& base = measured("base", 1);
    const auto& fast = measured("M_zeta 80", 1);
    EXPECT_GT(fast.growthRate, 1.5 * base.growthRate);
}

TEST(Table1Trends, HigherLatentHeatGrowsSlowerWithMoreBranches) {
    const auto& base = measured("base", 1);
    const auto& k = measured("K 4.35", 1);
    EXPECT_LT(k.growthRate, 0.9 * base.growthRate);
    EXPECT_GT(k.branchiness, base.branchiness + kBranchinessGapK);
}

TEST(Table1Trends, HigherDiffusivityGivesFewerSideBranches) {
    const auto& base = measured("base", 1);
    const auto& lowA = measured("a 0.0006", 1);
    EXPECT_GT(lowA.branchiness, base.branchiness + kBranchinessGapA);
}

// The liquid's disorder survives into the solid where the orientation relaxes slowly.
TEST(Table1Trends, LowerOrientationMobilityLowersTheSymmetryScore) {
    for (uint64_t seed : {1, 2}) {
        const auto& base = measured("base", seed);
        const auto& slow = measured("M_ori 2500", seed);
        EXPECT_EQ(base.arms, 6) << "seed " << seed;
        EXPECT_LT(slow.score, base.score - kScoreGap) << "seed " << seed;
    }
}

}  // namespace
