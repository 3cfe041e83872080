#pragma once
// "Did you mean" for unknown flags and keys.

#include <string>
#include <vector>

namespace daasim {

// The candidate closest to `word` by edit distance, or "" when none is close enough
// (distance at most max(2, |word|/3)).
std::string ClosestMatch(const std::string& word, const std::vector<std::string>& candidates);

// " (did you mean 'x'?)" or "" — ready to append to an error message.
std::string DidYouMean(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace daasim
