#include "mrcs/error_text.h"

#include <algorithm>
#include <cctype>

namespace mrcs {

namespace {

constexpr size_t kShortPayload = 32;

bool is_payload_char(char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '+' || c == '/' || c == '=' || c == '%' || c == '-' ||
           c == '_';
}

// Replaces the payload after the comma of every "data:" URI with its length.
std::string cut_data_uris(const std::string& text) {
    std::string out;
    size_t at = 0;
    for (size_t start; (start = text.find("data:", at)) != std::string::npos;) {
        const size_t comma = text.find(',', start);
        if (comma == std::string::npos) break;
        size_t end = comma + 1;
        while (end < text.size() && is_payload_char(text[end])) ++end;
        out.append(text, at, comma + 1 - at);
        // Short payloads stay, and so does an already cut one: bounding twice changes nothing.
        if (end - comma - 1 > kShortPayload) out += "[" + std::to_string(end - comma - 1) + " characters]";
        else out.append(text, comma + 1, end - comma - 1);
        at = end;
    }
    return out + text.substr(at);
}

}  // namespace

std::string bounded_message(const std::string& text, size_t limit) {
    std::string line;
    for (char c : cut_data_uris(text)) {
        const bool space = c == '\n' || c == '\r' || c == '\t';
        if (space && (line.empty() || line.back() == ' ')) continue;
        line += space ? ' ' : c;
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    if (line.size() <= limit) return line;
    const std::string ellipsis = "...";
    size_t cut = limit > ellipsis.size() ? limit - ellipsis.size() : 0;
    while (cut > 0 && (static_cast<unsigned char>(line[cut]) & 0xC0) == 0x80) --cut;  // not inside a UTF-8 character
    return line.substr(0, cut) + ellipsis;
}

namespace {

// Levenshtein distance: insertions, deletions and substitutions.
size_t edit_distance(const std::string& a, const std::string& b) {
    std::vector<size_t> row(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
        size_t diagonal = row[0];
        row[0] = i;
        for (size_t j = 1; j <= b.size(); ++j) {
            const size_t above = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
            diagonal = above;
        }
    }
    return row[b.size()];
}

}  // namespace

std::string nearest_name(const std::string& word, const std::vector<std::string>& names) {
    std::string best;
    size_t best_distance = 0;
    for (const std::string& name : names) {
        const size_t d = edit_distance(word, name);
        if (best.empty() || d < best_distance) best = name, best_distance = d;
    }
    const size_t allowed = std::max<size_t>(2, std::max(word.size(), best.size()) / 3);
    return best_distance <= allowed ? best : std::string();
}

std::string did_you_mean(const std::string& word, const std::vector<std::string>& names) {
    const std::string name = nearest_name(word, names);
    return name.empty() ? std::string() : " (did you mean " + name + "?)";
}

}  // namespace mrcs
