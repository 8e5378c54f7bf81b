#include "error.h"

namespace rime {

std::string FileLoc::toString() const {
    std::string s = file.empty() ? std::string("<input>") : file;
    if (line > 0) {
        s.append(1, ':').append(std::to_string(line));
        if (column > 0) s.append(1, ':').append(std::to_string(column));
    }
    return s;
}

}  // namespace rime
