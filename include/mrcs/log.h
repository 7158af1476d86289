// The library's messages (warnings, what a study or a seed study did, progress lines) go through
// one sink, which the front end sets: the command line keeps the default (stderr), Python
// forwards them to its `logging` module. Thread safe: a sink may be called from any thread.
#pragma once

#include <functional>
#include <string>

namespace mrcs {

// Progress: a long loop's "how far" line, superseded by the loop's next one (a terminal redraws it
// in place). Info: what was done. Warning: something odd that did not stop the run.
enum class LogLevel { Progress, Info, Warning };

// Receives one message: a single line, without its newline.
using LogSink = std::function<void(LogLevel level, const std::string& message)>;

// Replaces the sink for every thread; an empty one restores the default: stderr, warnings prefixed
// "warning: ", progress lines redrawn in place on a terminal.
void set_log_sink(LogSink sink);

void log(LogLevel level, const std::string& message);
inline void log_info(const std::string& message) { log(LogLevel::Info, message); }
inline void log_warning(const std::string& message) { log(LogLevel::Warning, message); }

// printf's formatting, as a string: log_info(formatted("%zu runs", n)).
std::string formatted(const char* format, ...) __attribute__((format(printf, 1, 2)));

// Whether messages go to the default sink on a terminal, where progress lines can come often.
bool log_to_terminal();

}  // namespace mrcs
