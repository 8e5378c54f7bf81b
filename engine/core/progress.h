// Progress of long work: a bar with elapsed time and ETA when stderr is a
// terminal, periodic log lines otherwise (farm logs stay readable), nothing
// with --quiet. Updates are cheap and thread-safe; drawing is throttled.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace rime::core {

class ProgressReporter {
public:
    enum class Mode { Auto, Terminal, Log, Off };

    // `unit` names what is counted ("frames", "substeps").
    ProgressReporter(std::string title, int64_t total, std::string unit = "");
    ~ProgressReporter();

    ProgressReporter(const ProgressReporter&) = delete;
    ProgressReporter& operator=(const ProgressReporter&) = delete;

    void update(int64_t increment = 1);
    void finish();  // idempotent; prints the final line

    // Process-wide choices, set from --quiet and by tests.
    static void setMode(Mode mode);
    static void setLogInterval(double seconds);

    // "[=====>    ]  42% 10/24 frames  00:12 elapsed  ETA 00:16" (public for tests).
    static std::string formatLine(const std::string& title, int64_t done, int64_t total,
                                  const std::string& unit, double elapsedSeconds, int width);
    static std::string formatDuration(double seconds);

private:
    void draw(bool final);

    std::string mTitle, mUnit;
    int64_t mTotal;
    std::atomic<int64_t> mDone{0};
    std::chrono::steady_clock::time_point mStart;
    std::mutex mDrawMutex;
    double mLastDraw = -1.0;
    bool mFinished = false;
    Mode mMode;
};

}  // namespace rime::core
