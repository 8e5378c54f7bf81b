// Write-then-rename: an output is written under a temporary name in the same
// directory and renamed over the final name only when complete, so a crash,
// an error or Ctrl-C never leaves a truncated file behind.
#pragma once

#include <string>

namespace rime::core {

class AtomicOutput {
public:
    // Creates missing parent directories. Throws IoError if they can't be made.
    explicit AtomicOutput(std::string finalPath);
    ~AtomicOutput();  // removes the temporary file unless commit() succeeded

    AtomicOutput(const AtomicOutput&) = delete;
    AtomicOutput& operator=(const AtomicOutput&) = delete;

    const std::string& tempPath() const { return mTemp; }
    const std::string& finalPath() const { return mFinal; }

    // Renames the temporary file to the final path. Throws IoError on failure.
    void commit();

private:
    std::string mFinal;
    std::string mTemp;
    bool mCommitted = false;
};

// Convenience: writes `contents` atomically.
void writeFileAtomically(const std::string& path, const std::string& contents);

}  // namespace rime::core
