// Error messages a person can read: one line, a few hundred characters at most, with the data a
// parser quotes (a data URI's base64, a whole file) cut out.
#pragma once

#include <cstddef>
#include <string>

namespace mrcs {

constexpr size_t kMessageLimit = 300;

// `text` on one line, each data URI's payload replaced by its length ("data:...;base64,[N
// characters]"), cut to `limit` bytes (at a UTF-8 boundary, ending in "...").
std::string bounded_message(const std::string& text, size_t limit = kMessageLimit);

}  // namespace mrcs
