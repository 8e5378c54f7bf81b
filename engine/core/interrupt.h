// Cancellation of long operations (OpenVDB's interrupter idea). Ctrl-C sets a
// process-wide flag; loops poll an Interrupter between units of work (a
// frame, a substep, a tile, a chunk of particles) and throw Cancelled, so
// outputs in flight are discarded and nothing is left truncated.
#pragma once

namespace rime::core {

// Async-signal-safe: only sets an atomic flag.
void requestCancel() noexcept;
bool cancelRequested() noexcept;
void resetCancel() noexcept;  // for tests

// Installs SIGINT/SIGTERM handlers: the first signal requests a clean stop;
// a second one ends the process at once with exit code 130.
void installSignalHandlers();

class Interrupter {
public:
    virtual ~Interrupter() = default;
    virtual bool wasInterrupted() const { return cancelRequested(); }
    // Throws Cancelled when interrupted; call between units of work.
    void poll() const;
};

}  // namespace rime::core
