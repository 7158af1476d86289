// Progress of a long loop on stderr: silent for the first seconds, then a line every few seconds
// (or in place on a terminal) with the fraction done and the time left. Thread safe.
#pragma once

#include <atomic>
#include <chrono>
#include <mutex>
#include <string>

namespace mrcs {

class Progress {
public:
    Progress(std::string label, uint64_t total);
    ~Progress();
    void advance(uint64_t amount = 1);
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
};

}  // namespace mrcs
