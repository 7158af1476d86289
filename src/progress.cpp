#include "mrcs/progress.h"

#include "mrcs/log.h"

namespace mrcs {

namespace {
constexpr double kQuietSeconds = 2.0;
std::atomic<bool> silenced{false};
thread_local const StopFlag* this_thread_stop = nullptr;  // the StopScope's
std::mutex current_mutex;  // guards `current` and the loops' links to the one before
Progress* current = nullptr;
}  // namespace

std::optional<ProgressState> current_progress() {
    const std::lock_guard<std::mutex> lock(current_mutex);
    if (!current) return std::nullopt;
    return current->state();
}

StopScope::StopScope(const StopFlag& stop) : previous_(this_thread_stop) { this_thread_stop = &stop; }
StopScope::~StopScope() { this_thread_stop = previous_; }

void throw_if_stopped() {
    if (this_thread_stop && *this_thread_stop) throw Interrupted();
}

void Progress::silence() { silenced = true; }

Progress::Progress(std::string label, uint64_t total)
    : label_(std::move(label)), total_(total), start_(Clock::now()), tty_(log_to_terminal()),
      stop_(this_thread_stop) {
    const std::lock_guard<std::mutex> lock(current_mutex);
    previous_ = current;
    current = this;
}

Progress::~Progress() {
    {
        // Unlinked wherever it is in the chain: loops on other threads may end in any order.
        const std::lock_guard<std::mutex> lock(current_mutex);
        Progress** link = &current;
        while (*link && *link != this) link = &(*link)->previous_;
        if (*link) *link = previous_;
    }
    if (printed_) {
        const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
        log_info(formatted("%s: done in %.1f s", label_.c_str(), elapsed));
    }
}

ProgressState Progress::state() const { return {label_, done_.load(), total_}; }

void Progress::advance(uint64_t amount) {
    if (stop_ && *stop_) throw Interrupted();
    const uint64_t done = done_.fetch_add(amount) + amount;
    if (silenced) return;
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    if (elapsed < kQuietSeconds || done >= total_) return;
    std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
    // The first line at kQuietSeconds, then every half second on a terminal, every 10 s in a log.
    if (!lock.owns_lock() || (printed_ && elapsed - last_print_ < (tty_ ? 0.5 : 10.0))) return;
    last_print_ = elapsed;
    printed_ = true;
    const double fraction = static_cast<double>(done) / static_cast<double>(total_);
    const double left = elapsed * (1.0 - fraction) / fraction;
    log(LogLevel::Progress, formatted("%s: %5.1f%%  %.0f s elapsed, about %.0f s left", label_.c_str(), 100.0 * fraction,
                                      elapsed, left));
}

}  // namespace mrcs
