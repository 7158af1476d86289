// Error messages a person can read: one line, a few hundred characters at most, with the data a
// parser quotes (a data URI's base64, a whole file) cut out.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace mrcs {

constexpr size_t kMessageLimit = 300;

// `text` on one line, each data URI's payload replaced by its length ("data:...;base64,[N
// characters]"), cut to `limit` bytes (at a UTF-8 boundary, ending in "...").
std::string bounded_message(const std::string& text, size_t limit = kMessageLimit);

// The name among `names` nearest to `word` (fewest single-character edits), for "did you mean
// NAME?"; empty when none is close enough to be a typing slip (more edits than a third of the
// longer word, at least 2 allowed).
std::string nearest_name(const std::string& word, const std::vector<std::string>& names);
// " (did you mean NAME?)" for nearest_name, else empty.
std::string did_you_mean(const std::string& word, const std::vector<std::string>& names);

}  // namespace mrcs
