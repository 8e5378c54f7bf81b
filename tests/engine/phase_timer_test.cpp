#include "core/phase_timer.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

namespace {

using rime::core::PhaseTimer;

TEST(PhaseTimer, DisabledRecordsNothing) {
    PhaseTimer t;
    t.restart();
    t.mark("a");
    EXPECT_TRUE(t.totals().empty());
}

TEST(PhaseTimer, ChargesEachIntervalToItsPhaseInFirstMarkedOrder) {
    PhaseTimer t;
    t.enable(true);
    for (int round = 0; round < 2; ++round) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        t.mark("slow");
        t.mark("fast");
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        t.restart();  // the 200 ms are charged to nothing
    }
    ASSERT_EQ(t.totals().size(), 2u);
    EXPECT_EQ(t.totals()[0].first, "slow");
    EXPECT_EQ(t.totals()[1].first, "fast");
    EXPECT_GE(t.totals()[0].second, 0.020);
    // Had a 200 ms pause been charged, "slow" or "fast" would hold at least 0.4 s.
    EXPECT_LT(t.totals()[0].second, 0.4);
    EXPECT_LT(t.totals()[1].second, 0.4);
    EXPECT_LT(t.totals()[1].second, t.totals()[0].second);
    t.clear();
    EXPECT_TRUE(t.totals().empty());
}

}  // namespace
