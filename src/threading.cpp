#include "mrcs/threading.h"

#include <pmmintrin.h>
#include <xmmintrin.h>

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/task_scheduler_observer.h>

namespace mrcs {

void set_flush_denormals() {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

FlushDenormalsScope::FlushDenormalsScope() : saved_(_mm_getcsr()) { set_flush_denormals(); }
FlushDenormalsScope::~FlushDenormalsScope() { _mm_setcsr(saved_); }

namespace {

class FlushDenormalsObserver : public tbb::task_scheduler_observer {
public:
    FlushDenormalsObserver() { observe(true); }
    ~FlushDenormalsObserver() override { observe(false); }
    void on_scheduler_entry(bool) override { set_flush_denormals(); }
};

}  // namespace

int active_threads() {
    return static_cast<int>(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
}

struct ThreadScope::Impl {
    tbb::global_control control;
    FlushDenormalsObserver observer;
    explicit Impl(int threads) : control(tbb::global_control::max_allowed_parallelism, threads) {}
};

ThreadScope::ThreadScope(int threads) {
    set_flush_denormals();
    threads_ = threads > 0 ? threads : tbb::info::default_concurrency();
    impl_ = std::make_unique<Impl>(threads_);
}

ThreadScope::~ThreadScope() = default;

}  // namespace mrcs
