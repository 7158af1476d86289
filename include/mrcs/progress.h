// Progress of a long loop, as lines of the log sink (log.h): silent for the first seconds, then a
// line every few seconds (or more often, redrawn in place, on a terminal) with the fraction done and
// the time left, and one when it is done. Thread safe.
#pragma once

#include "mrcs/common.h"

#include <atomic>
#include <chrono>
#include <mutex>
#include <optional>
#include <string>

namespace mrcs {

// How a run stopped by its StopFlag ends: in a loop, so before the files of its render are written.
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

// A render's stop request. A front end that runs renders on threads of their own (Python) gives
// each render its own, so stopping one leaves the others running.
using StopFlag = std::atomic<bool>;

// While it lives, the loops this thread starts (whichever threads advance them) and its
// throw_if_stopped() throw Interrupted once `stop` is set. A thread outside any scope is never
// stopped (the command line ends at a signal instead: interrupt.h).
class StopScope {
public:
    explicit StopScope(const StopFlag& stop);
    ~StopScope();
    StopScope(const StopScope&) = delete;
    StopScope& operator=(const StopScope&) = delete;

private:
    const StopFlag* previous_;
};
void throw_if_stopped();

class Progress {
public:
    Progress(std::string label, uint64_t total);
    ~Progress();
    // Throws Interrupted once the stop flag of the scope it started in is set.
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
    const StopFlag* stop_;  // its thread's at its start, or none
};

}  // namespace mrcs
