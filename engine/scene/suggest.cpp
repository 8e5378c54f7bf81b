#include "scene/suggest.h"

#include <algorithm>
#include <cctype>

namespace rime::scene {

namespace {

std::string lowered(std::string_view s) {
    std::string out(s);
    for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return out;
}

int maxEdits(std::size_t length) {
    if (length <= 3) return 1;
    if (length <= 6) return 2;
    return 3;
}

}  // namespace

int editDistance(std::string_view a, std::string_view b) {
    const std::size_t n = a.size(), m = b.size();
    // Three rolling rows: the transposition step looks two rows back.
    std::vector<int> prev2(m + 1), prev(m + 1), cur(m + 1);
    for (std::size_t j = 0; j <= m; ++j) prev[j] = static_cast<int>(j);
    for (std::size_t i = 1; i <= n; ++i) {
        cur[0] = static_cast<int>(i);
        for (std::size_t j = 1; j <= m; ++j) {
            const int cost = a[i - 1] == b[j - 1] ? 0 : 1;
            int d = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + cost});
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
                d = std::min(d, prev2[j - 2] + 1);
            cur[j] = d;
        }
        std::swap(prev2, prev);
        std::swap(prev, cur);
    }
    return prev[m];
}

std::optional<std::string> closestMatch(std::string_view word,
                                        const std::vector<std::string>& candidates) {
    const std::string w = lowered(word);
    const int limit = maxEdits(word.size());
    std::optional<std::string> best;
    int bestDistance = limit + 1;
    for (const std::string& c : candidates) {
        if (c == word) return std::nullopt;
        const std::string lc = lowered(c);
        // One edit is a third of a short word: "gpu" is not a slip for "cpu".
        if (w.size() <= 3 && (w.empty() || lc.empty() || w[0] != lc[0])) continue;
        const int d = editDistance(w, lc);
        if (d < bestDistance) {
            bestDistance = d;
            best = c;
        }
    }
    return best;
}

}  // namespace rime::scene
