#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/atomic_file.h"
#include "core/error.h"

namespace fs = std::filesystem;

namespace {
fs::path scratch(const char* name) {
    fs::path d = fs::path(RIME_BINARY_DIR) / "test-scratch" / name;
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

TEST(AtomicOutput, CommitRenames) {
    const fs::path d = scratch("atomic-commit");
    const std::string target = (d / "sub" / "out.0001.vdb").string();
    {
        rime::core::AtomicOutput out(target);
        EXPECT_NE(out.tempPath(), target);
        EXPECT_EQ(fs::path(out.tempPath()).extension(), ".vdb");  // libraries sniff suffixes
        std::ofstream(out.tempPath()) << "data";
        EXPECT_FALSE(fs::exists(target));
        out.commit();
    }
    EXPECT_TRUE(fs::exists(target));
    EXPECT_EQ(std::distance(fs::directory_iterator(d / "sub"), fs::directory_iterator{}), 1);
}

TEST(AtomicOutput, AbandonedWriteLeavesNothing) {
    const fs::path d = scratch("atomic-abandon");
    const std::string target = (d / "out.exr").string();
    try {
        rime::core::AtomicOutput out(target);
        std::ofstream(out.tempPath()) << "partial";
        throw rime::Cancelled();
    } catch (const rime::Cancelled&) {
    }
    EXPECT_TRUE(fs::is_empty(d));
}

TEST(AtomicOutput, KeepsOldFileUntilCommit) {
    const fs::path d = scratch("atomic-replace");
    const std::string target = (d / "f.txt").string();
    rime::core::writeFileAtomically(target, "old");
    {
        rime::core::AtomicOutput out(target);
        std::ofstream(out.tempPath()) << "new";
        std::ifstream in(target);
        std::string s;
        in >> s;
        EXPECT_EQ(s, "old");
    }
    std::ifstream in(target);
    std::string s;
    in >> s;
    EXPECT_EQ(s, "old");  // not committed: the previous version survives
}
}  // namespace
