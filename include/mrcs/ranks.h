// The processes of one job (MPI ranks, docs/DESIGN.md section 10): how work is dealt among them and the
// few collectives the renderers need. Built without MPI, or started without mpirun/srun, there is
// one rank and every collective is free. No other file touches MPI's API.
//
// Failure: a rank that throws reports its message with fail(); every collective, and finish(),
// first agrees on whether some rank has failed, so the others stop at their next collective with
// that rank's message (RankFailure) instead of waiting for it forever.
#pragma once

#include "mrcs/common.h"

#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <type_traits>
#include <vector>

namespace mrcs {

// Another rank failed; what() is its message, prefixed with its rank.
class RankFailure : public Error {
public:
    using Error::Error;
};

class Ranks {
public:
    // Starts MPI (when built with it) and makes every rank but the root quiet on stdout and in
    // progress lines. Call first thing in main; throws when started as many ranks without MPI.
    static void init(int* argc, char*** argv);
    static void shutdown();
    // Every process of the job, and this process alone (for work dealt whole to one rank).
    static const Ranks& world();
    static const Ranks& self();
    static bool built_with_mpi();

    int rank() const { return rank_; }
    int size() const { return size_; }
    bool root() const { return rank_ == 0; }
    // Item k of a list split among the ranks (tiles, row blocks, image rows): dealt round robin,
    // so that neighbouring items, which cost alike, go to different ranks.
    bool owns(size_t k) const { return k % static_cast<size_t>(size_) == static_cast<size_t>(rank_); }
    std::vector<size_t> owned(size_t items) const;

    // Collectives: every rank calls them in the same order.
    // Sends the root each item other ranks own: `bytes(k)` is item k's size, `pack(k, out)` writes
    // it on its owner, `unpack(k, in)` stores it on the root.
    void gather_items(size_t items, const std::function<size_t(size_t)>& bytes,
                      const std::function<void(size_t, char*)>& pack,
                      const std::function<void(size_t, const char*)>& unpack) const;
    // Items whose elements are `first[k]..first[k+1]` of `data`: the root ends with all of them.
    template <class T>
    void gather_ranges(std::vector<T>& data, const std::vector<uint32_t>& first) const;
    // The root's bytes, on every rank.
    void broadcast(std::vector<char>& bytes) const;
    template <class T>
    void broadcast(std::vector<T>& values) const;
    // Each rank's text, on the root in rank order (others get an empty list).
    std::vector<std::string> gather_strings(const std::string& text) const;
    uint64_t sum(uint64_t value) const;  // on every rank
    double max(double value) const;      // on every rank
    // A collective of its own where every rank must have got so far (after loading, at the end of
    // a command): throws RankFailure if some rank failed.
    void agree() const { check(); }
    // Reports this rank's failure to the others (they throw at their next collective) and returns
    // the message every rank agreed on (the lowest failing rank's, prefixed with its rank when
    // there are several); the caller then exits non-zero.
    std::string fail(const std::string& message) const;

    // What this rank spent in collectives (including waiting for slower ranks) and sent.
    struct Traffic {
        double seconds = 0.0;
        uint64_t bytes_sent = 0;
    };
    Traffic traffic() const { return traffic_; }

private:
    Ranks(int rank, int size) : rank_(rank), size_(size) {}
    void check() const;  // throws RankFailure if some rank failed
    int rank_, size_;
    mutable Traffic traffic_;
};

template <class T>
void Ranks::gather_ranges(std::vector<T>& data, const std::vector<uint32_t>& first) const {
    static_assert(std::is_trivially_copyable_v<T>);
    gather_items(
        first.size() - 1, [&](size_t k) { return (first[k + 1] - first[k]) * sizeof(T); },
        [&](size_t k, char* out) { std::memcpy(out, data.data() + first[k], (first[k + 1] - first[k]) * sizeof(T)); },
        [&](size_t k, const char* in) { std::memcpy(data.data() + first[k], in, (first[k + 1] - first[k]) * sizeof(T)); });
}

template <class T>
void Ranks::broadcast(std::vector<T>& values) const {
    static_assert(std::is_trivially_copyable_v<T>);
    if (size_ == 1) return;
    std::vector<char> bytes(values.size() * sizeof(T));
    if (root()) std::memcpy(bytes.data(), values.data(), bytes.size());
    broadcast(bytes);
    values.resize(bytes.size() / sizeof(T));
    std::memcpy(values.data(), bytes.data(), bytes.size());
}

}  // namespace mrcs
