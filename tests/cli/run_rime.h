// Shared by the CLI test files: run the built rime executable from the
// source directory (so scene paths in messages are the repo-relative ones
// users see), capturing exit code, stdout and stderr.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace rime::testing {

namespace fs = std::filesystem;

inline const std::string kRime = std::string(RIME_BINARY_DIR) + "/bin/rime";
inline const std::string kSource = RIME_SOURCE_DIR;

struct Result {
    int code = -1;
    std::string out, err;
};

inline std::string slurp(const fs::path& p) {
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

// A fresh, empty scratch folder under the build tree.
inline fs::path scratch(const std::string& name) {
    fs::path d = fs::path(RIME_BINARY_DIR) / "test-scratch" / name;
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

// `args` are already shell-quoted where needed; stdout/stderr go to files in `dir`.
inline Result run(const std::string& args, const fs::path& dir) {
    const fs::path out = dir / "stdout.txt", err = dir / "stderr.txt";
    const std::string cmd = "cd '" + kSource + "' && '" + kRime + "' " + args + " >'" +
                            out.string() + "' 2>'" + err.string() + "'";
    const int status = std::system(cmd.c_str());
    Result r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
}

inline std::vector<std::string> lines(const std::string& text) {
    std::vector<std::string> v;
    std::istringstream s(text);
    for (std::string l; std::getline(s, l);) v.push_back(l);
    return v;
}

}  // namespace rime::testing
