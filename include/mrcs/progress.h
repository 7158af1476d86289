// Progress of a long loop on stderr: silent for the first seconds, then a line every few seconds
// (or in place on a terminal) with the fraction done and the time left. Thread safe.
#pragma once

#include "mrcs/common.h"

#include <atomic>
#include <chrono>
#include <mutex>
#include <optional>
#include <string>

namespace mrcs {

// How a run stopped by request_stop() ends: in a loop, so before the files of its render are written.
class Interrupted : public Error {
public:
    Interrupted() : Error("interrupted") {}
};

// What a front end that runs renders on a thread of its own and watches them (Python) sees: the
// loop that started last and still runs, its steps done and its total.
struct ProgressState {
    std::string label;
    uint64_t done = 0, total = 0;
};
std::optional<ProgressState> current_progress();
// From now on every loop's next advance() throws Interrupted, and so does throw_if_stopped(),
// until clear_stop().
void request_stop();
void clear_stop();
void throw_if_stopped();

class Progress {
public:
    Progress(std::string label, uint64_t total);
    ~Progress();
    // Throws Interrupted once request_stop() was called.
    void advance(uint64_t amount = 1);
    ProgressState state() const;
    // No progress lines from this process from now on (MPI ranks other than the root).
    static void silence();

private:
    using Clock = std::chrono::steady_clock;
    std::string label_;
    uint64_t total_;
    std::atomic<uint64_t> done_{0};
    Clock::time_point start_;
    double last_print_ = 0.0;
    bool printed_ = false, tty_;
    std::mutex mutex_;
    Progress* previous_;  // the loop that was current before this one
};

}  // namespace mrcs
