// Thread count control and the floating-point mode every worker must run in.
#pragma once

#include <memory>

namespace mrcs {

// Flush denormals to zero (FTZ and DAZ) on the calling thread: Embree's recommendation, and the
// same mode on every thread keeps output independent of the thread count.
void set_flush_denormals();

// While alive: the calling thread flushes denormals (as set_flush_denormals), restored after, so
// that serial arithmetic outside the workers (the sums of progressive passes) is the same on any thread.
class FlushDenormalsScope {
public:
    FlushDenormalsScope();
    ~FlushDenormalsScope();
    FlushDenormalsScope(const FlushDenormalsScope&) = delete;
    FlushDenormalsScope& operator=(const FlushDenormalsScope&) = delete;

private:
    unsigned saved_;
};

// The number of worker threads TBB may use now.
int active_threads();

// While alive: at most `threads` TBB workers (0 = all cores), each set to flush denormals on entry.
class ThreadScope {
public:
    explicit ThreadScope(int threads);
    ~ThreadScope();
    int threads() const { return threads_; }

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    int threads_;
};

}  // namespace mrcs
