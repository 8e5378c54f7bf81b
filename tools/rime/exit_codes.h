// Exit codes of every rime subcommand (documented in docs/cli.md).
#pragma once

namespace rime::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;      // a run failed: I/O, device, numerical trouble
inline constexpr int kExitBadInput = 2;     // invalid scene, options or input file
inline constexpr int kExitInterrupted = 130;  // stopped by Ctrl-C / SIGTERM (128 + SIGINT)

}  // namespace rime::cli
