// Wall time per named phase of a repeated computation (the film substep's stages), for the
// benchmarks' breakdowns. Disabled (the default) it costs one branch per mark. Enabled, every
// mark waits for the device first, so the phases are timed honestly but the whole runs
// slower: never leave it on in a timing of the whole. Marks inside core::concurrently's
// branches wait for the whole device as well, so an enabled timer charges each branch its own
// cost, as if the branches ran one after another.
#pragma once

#include <chrono>
#include <string>
#include <utility>
#include <vector>

#include "core/device.h"

namespace rime::core {

class PhaseTimer {
public:
    explicit PhaseTimer(Device device = Device::Cpu) : mDevice(device) {}

    void enable(bool on) {
        mEnabled = on;
        restart();
    }
    // Starts the clock for the next phase without charging the time since the last mark.
    void restart();
    // Charges the time since the last mark (or restart) to `phase` and restarts the clock.
    void mark(const char* phase);
    // (phase, total seconds) in the order the phases were first marked.
    const std::vector<std::pair<std::string, double>>& totals() const { return mTotals; }
    // The launches and host waits (cudaTraffic) charged to each phase, in totals()' order.
    const std::vector<CudaTraffic>& traffic() const { return mTraffic; }
    void clear() {
        mTotals.clear();
        mTraffic.clear();
    }

private:
    Device mDevice;
    bool mEnabled = false;
    std::chrono::steady_clock::time_point mLast{};
    std::vector<std::pair<std::string, double>> mTotals;
    std::vector<CudaTraffic> mTraffic;
    CudaTraffic mLastTraffic{};
};

}  // namespace rime::core
