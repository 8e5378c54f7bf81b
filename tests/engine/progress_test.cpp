#include <gtest/gtest.h>

#include "core/error.h"
#include "core/interrupt.h"
#include "core/progress.h"

namespace {
using rime::core::ProgressReporter;

TEST(Progress, LineFormat) {
    EXPECT_EQ(ProgressReporter::formatLine("sim", 12, 24, "frames", 30.0, 10),
              "sim [=====>    ]  50% 12/24 frames  00:30 elapsed  ETA 00:30");
    EXPECT_EQ(ProgressReporter::formatLine("sim", 24, 24, "frames", 3725.0, 0),
              "sim 100% 24/24 frames  1:02:05 elapsed");
    EXPECT_EQ(ProgressReporter::formatLine("x", 0, 10, "", 1.0, 4),
              "x [>   ]   0% 0/10  00:01 elapsed");
}

TEST(Progress, Duration) {
    EXPECT_EQ(ProgressReporter::formatDuration(59.4), "00:59");
    EXPECT_EQ(ProgressReporter::formatDuration(61), "01:01");
    EXPECT_EQ(ProgressReporter::formatDuration(-1), "--:--");
}

TEST(Interrupter, PollThrowsOnceCancelled) {
    rime::core::resetCancel();
    rime::core::Interrupter in;
    EXPECT_NO_THROW(in.poll());
    rime::core::requestCancel();
    EXPECT_THROW(in.poll(), rime::Cancelled);
    rime::core::resetCancel();
    EXPECT_NO_THROW(in.poll());
}
}  // namespace
