#include "log.h"

#include <atomic>
#include <cstdio>
#include <mutex>

#include "error.h"

namespace rime::core {
namespace {
std::atomic<int> gLevel{static_cast<int>(LogLevel::Info)};
std::mutex gLogMutex;
std::string gStatus;  // the progress line currently drawn on the terminal
const char* label(LogLevel l) {
    switch (l) {
        case LogLevel::Error: return "error";
        case LogLevel::Warning: return "warning";
        case LogLevel::Info: return "info";
        case LogLevel::Verbose: return "verbose";
        case LogLevel::Debug: return "debug";
    }
    return "?";
}
}  // namespace

LogLevel parseLogLevel(std::string_view t) {
    if (t == "error") return LogLevel::Error;
    if (t == "warning" || t == "warn") return LogLevel::Warning;
    if (t == "info") return LogLevel::Info;
    if (t == "verbose") return LogLevel::Verbose;
    if (t == "debug") return LogLevel::Debug;
    throw InputError("unknown log level '" + std::string(t) +
                     "': expected error, warning, info, verbose or debug");
}

void setLogLevel(LogLevel level) { gLevel.store(static_cast<int>(level)); }
LogLevel logLevel() { return static_cast<LogLevel>(gLevel.load()); }
bool logEnabled(LogLevel level) { return static_cast<int>(level) <= gLevel.load(); }

void logMessage(LogLevel level, std::string_view message) {
    std::string line = "rime: ";
    line += label(level);
    line += ": ";
    line += message;
    line += '\n';
    std::lock_guard<std::mutex> lock(gLogMutex);
    if (!gStatus.empty()) std::fputs("\r\033[K", stderr);
    std::fwrite(line.data(), 1, line.size(), stderr);
    if (!gStatus.empty()) std::fputs(gStatus.c_str(), stderr);
    std::fflush(stderr);
}

void setStatusLine(std::string_view text) {
    std::lock_guard<std::mutex> lock(gLogMutex);
    gStatus.assign(text);
    std::fputs("\r\033[K", stderr);
    std::fputs(gStatus.c_str(), stderr);
    std::fflush(stderr);
}

void clearStatusLine(bool keep) {
    std::lock_guard<std::mutex> lock(gLogMutex);
    if (gStatus.empty()) return;
    std::fputs(keep ? "\n" : "\r\033[K", stderr);
    std::fflush(stderr);
    gStatus.clear();
}

}  // namespace rime::core
