#include "mrcs/interrupt.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstring>

namespace mrcs {

namespace {

constexpr int kSlots = 64;
constexpr size_t kPathMax = 4096;

// A slot is free, being written (the handler skips it), or holds a registered path.
enum SlotState : int { kFree, kBusy, kRegistered };

struct Slot {
    std::atomic<int> state{kFree};
    char path[kPathMax];
};
static_assert(std::atomic<int>::is_always_lock_free, "the handler reads the slots' states");

Slot slots[kSlots];

extern "C" void on_interrupt(int signal) {
    for (Slot& s : slots)
        if (s.state.load() == kRegistered) unlink(s.path);
    const char message[] = "mrcs: interrupted\n";
    ssize_t ignored = write(STDERR_FILENO, message, sizeof message - 1);
    (void)ignored;
    _exit(128 + signal);
}

}  // namespace

void install_interrupt_handlers() {
    struct sigaction action {};
    action.sa_handler = on_interrupt;
    sigemptyset(&action.sa_mask);
    sigaddset(&action.sa_mask, SIGINT);  // one handler at a time
    sigaddset(&action.sa_mask, SIGTERM);
    for (int signal : {SIGINT, SIGTERM}) {
        struct sigaction previous {};
        // A signal ignored at start (a shell's background job) stays ignored, as POSIX programs do.
        if (sigaction(signal, nullptr, &previous) == 0 && previous.sa_handler == SIG_IGN) continue;
        sigaction(signal, &action, nullptr);
    }
}

InFlightFile::InFlightFile(const std::string& path) {
    if (path.size() >= kPathMax) return;
    for (int i = 0; i < kSlots; ++i) {
        int expected = kFree;
        if (!slots[i].state.compare_exchange_strong(expected, kBusy)) continue;
        std::memcpy(slots[i].path, path.c_str(), path.size() + 1);
        slots[i].state.store(kRegistered);
        slot_ = i;
        return;
    }
}

InFlightFile::~InFlightFile() {
    if (slot_ >= 0) slots[slot_].state.store(kFree);
}

}  // namespace mrcs
