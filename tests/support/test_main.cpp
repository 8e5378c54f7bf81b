// Shared test main: --threads N sets the CPU pool size, so any suite can be
// rerun with other thread counts (determinism checks do this in-process too).
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <string>

#include "core/parallel.h"

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    for (int i = 1; i < argc; ++i) {
        if (std::strncmp(argv[i], "--threads=", 10) == 0)
            rime::core::setThreadCount(std::atoi(argv[i] + 10));
    }
    return RUN_ALL_TESTS();
}
