#include "mrcs/log.h"

#include <unistd.h>

#include <cstdarg>
#include <cstdio>
#include <memory>
#include <mutex>

namespace mrcs {

namespace {

std::mutex sink_mutex;
std::shared_ptr<const LogSink> custom_sink;  // null: the default

bool stderr_is_terminal() {
    static const bool terminal = isatty(STDERR_FILENO);
    return terminal;
}

void to_stderr(LogLevel level, const std::string& message) {
    static std::mutex mutex;
    static bool progress_open = false;  // a terminal's progress line, not yet ended by a newline
    const std::lock_guard<std::mutex> lock(mutex);
    const bool in_place = stderr_is_terminal();
    // On a terminal, the next line replaces an open progress line.
    const char* clear = in_place && progress_open ? "\r\033[K" : "";
    const char* prefix = level == LogLevel::Warning ? "warning: " : "";
    const bool open = in_place && level == LogLevel::Progress;
    std::fprintf(stderr, "%s%s%s%s", clear, prefix, message.c_str(), open ? "" : "\n");
    std::fflush(stderr);
    progress_open = open;
}

}  // namespace

void set_log_sink(LogSink sink) {
    const std::lock_guard<std::mutex> lock(sink_mutex);
    custom_sink = sink ? std::make_shared<const LogSink>(std::move(sink)) : nullptr;
}

void log(LogLevel level, const std::string& message) {
    std::shared_ptr<const LogSink> sink;
    {
        const std::lock_guard<std::mutex> lock(sink_mutex);
        sink = custom_sink;
    }
    // Called outside the lock: a sink may block (Python's waits for the GIL).
    if (sink) (*sink)(level, message);
    else to_stderr(level, message);
}

std::string formatted(const char* format, ...) {
    va_list args, again;
    va_start(args, format);
    va_copy(again, args);
    const int size = std::vsnprintf(nullptr, 0, format, args);
    va_end(args);
    std::string text(size > 0 ? static_cast<size_t>(size) : 0, '\0');
    if (size > 0) std::vsnprintf(text.data(), text.size() + 1, format, again);
    va_end(again);
    return text;
}

bool log_to_terminal() {
    const std::lock_guard<std::mutex> lock(sink_mutex);
    return !custom_sink && stderr_is_terminal();
}

}  // namespace mrcs
