// Edit distance and "did you mean" thresholds.
#include <gtest/gtest.h>

#include "scene/suggest.h"

namespace {

using rime::scene::closestMatch;
using rime::scene::editDistance;

TEST(EditDistance, CountsTheFourKindsOfSlip) {
    EXPECT_EQ(editDistance("count", "count"), 0);
    EXPECT_EQ(editDistance("cuont", "count"), 1);   // adjacent swap
    EXPECT_EQ(editDistance("coutn", "count"), 1);   // adjacent swap at the end
    EXPECT_EQ(editDistance("cont", "count"), 1);    // deletion
    EXPECT_EQ(editDistance("countt", "count"), 1);  // insertion
    EXPECT_EQ(editDistance("coumt", "count"), 1);   // substitution
    EXPECT_EQ(editDistance("", "abc"), 3);
    EXPECT_EQ(editDistance("abc", ""), 3);
    EXPECT_EQ(editDistance("kitten", "sitting"), 3);
    // Optimal string alignment: a swapped pair is not edited again.
    EXPECT_EQ(editDistance("ca", "abc"), 3);
}

TEST(ClosestMatch, SuggestsOnlyLikelySlips) {
    const std::vector<std::string> keys = {"shape", "count", "size", "center", "jitter", "spin"};
    EXPECT_EQ(closestMatch("cuont", keys), "count");
    EXPECT_EQ(closestMatch("Count", keys), "count");  // case-insensitive
    EXPECT_EQ(closestMatch("centre", keys), "center");
    EXPECT_EQ(closestMatch("jiter", keys), "jitter");
    EXPECT_EQ(closestMatch("banana", keys), std::nullopt);
    EXPECT_EQ(closestMatch("radius", keys), std::nullopt);
    EXPECT_EQ(closestMatch("count", keys), std::nullopt);  // exact: nothing to suggest
}

TEST(ClosestMatch, ShortWordsAllowOneEdit) {
    const std::vector<std::string> keys = {"dog", "v"};
    EXPECT_EQ(closestMatch("dgo", keys), "dog");
    EXPECT_EQ(closestMatch("dxx", keys), std::nullopt);
    EXPECT_EQ(closestMatch("gpu", {"cpu", "cuda"}), std::nullopt);  // first letters differ
    EXPECT_EQ(closestMatch("cpv", {"cpu", "cuda"}), "cpu");
}

TEST(ClosestMatch, TiesGoToTheEarliestCandidate) {
    EXPECT_EQ(closestMatch("coats", {"boats", "goats"}), "boats");
    EXPECT_EQ(closestMatch("coats", {"goats", "boats"}), "goats");
}

}  // namespace
