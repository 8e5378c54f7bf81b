#include "core/phase_timer.h"

#include "core/memory.h"

namespace rime::core {

void PhaseTimer::restart() {
    if (!mEnabled) return;
    deviceSynchronize(mDevice);
    mLast = std::chrono::steady_clock::now();
}

void PhaseTimer::mark(const char* phase) {
    if (!mEnabled) return;
    deviceSynchronize(mDevice);
    const auto now = std::chrono::steady_clock::now();
    const double seconds = std::chrono::duration<double>(now - mLast).count();
    mLast = now;
    for (auto& [name, total] : mTotals)
        if (name == phase) {
            total += seconds;
            return;
        }
    mTotals.emplace_back(phase, seconds);
}

}  // namespace rime::core
