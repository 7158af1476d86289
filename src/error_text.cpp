#include "mrcs/error_text.h"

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

}  // namespace mrcs
