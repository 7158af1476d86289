#include "mrcs/ranks.h"

#include "mrcs/progress.h"
#include "mrcs/report.h"

#include <cstdio>
#include <cstdlib>
#include <memory>

#ifdef MRCS_WITH_MPI
#include <mpi.h>
#endif

namespace mrcs {

namespace {

std::unique_ptr<Ranks> world_ranks;

// A launcher (mpirun, srun) that starts ranks leaves one of these in each one's environment.
int launched_ranks() {
    for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE", "SLURM_STEP_NUM_TASKS"})
        if (const char* value = std::getenv(name)) return std::max(1, std::atoi(value));
    return 1;
}

#ifdef MRCS_WITH_MPI
bool mpi_started = false;
// MPI's counts are ints: large messages go in pieces.
constexpr size_t kPiece = size_t(1) << 30;

void send_bytes(const char* data, size_t size, int to) {
    for (size_t done = 0; done < size; done += kPiece)
        MPI_Send(data + done, static_cast<int>(std::min(kPiece, size - done)), MPI_BYTE, to, 0, MPI_COMM_WORLD);
}

void receive_bytes(char* data, size_t size, int from) {
    for (size_t done = 0; done < size; done += kPiece)
        MPI_Recv(data + done, static_cast<int>(std::min(kPiece, size - done)), MPI_BYTE, from, 0, MPI_COMM_WORLD,
                 MPI_STATUS_IGNORE);
}

void broadcast_bytes(char* data, size_t size, int from) {
    for (size_t done = 0; done < size; done += kPiece)
        MPI_Bcast(data + done, static_cast<int>(std::min(kPiece, size - done)), MPI_BYTE, from, MPI_COMM_WORLD);
}

// Agrees on the lowest failing rank (size() when none failed) and hands round its message.
std::string agree_on_failure(int mine, int size, const std::string& message, int* failed) {
    MPI_Allreduce(&mine, failed, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    if (*failed == size) return "";
    std::vector<char> text(message.begin(), message.end());
    uint64_t length = text.size();
    MPI_Bcast(&length, 1, MPI_UINT64_T, *failed, MPI_COMM_WORLD);
    text.resize(length);
    broadcast_bytes(text.data(), text.size(), *failed);
    return "rank " + std::to_string(*failed) + " of " + std::to_string(size) + ": " +
           std::string(text.begin(), text.end());
}
#endif

}  // namespace

bool Ranks::built_with_mpi() {
#ifdef MRCS_WITH_MPI
    return true;
#else
    return false;
#endif
}

void Ranks::init(int* argc, char*** argv) {
    const int launched = launched_ranks();
    int rank = 0, size = 1;
#ifdef MRCS_WITH_MPI
    if (launched > 1) {
        int provided = 0;
        // Only the main thread calls MPI; TBB's workers never do.
        MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
        mpi_started = true;
        MPI_Comm_rank(MPI_COMM_WORLD, &rank);
        MPI_Comm_size(MPI_COMM_WORLD, &size);
    }
#else
    (void)argc;
    (void)argv;
    if (launched > 1)
        throw Error("started as one of " + std::to_string(launched) +
                    " ranks, but this mrcs was built without MPI (install libopenmpi-dev and rebuild, or configure "
                    "with -DMRCS_MPI=ON); run it as one process");
#endif
    world_ranks.reset(new Ranks(rank, size));
    if (rank != 0) {
        // Only the root speaks: the others' summaries and progress would repeat its own.
        if (!std::freopen("/dev/null", "w", stdout)) throw Error("cannot silence stdout on rank " + std::to_string(rank));
        Progress::silence();
    }
}

void Ranks::shutdown() {
#ifdef MRCS_WITH_MPI
    if (mpi_started) MPI_Finalize();
    mpi_started = false;
#endif
}

const Ranks& Ranks::world() {
    if (!world_ranks) world_ranks.reset(new Ranks(0, 1));  // a library user that never called init()
    return *world_ranks;
}

const Ranks& Ranks::self() {
    static const Ranks alone(0, 1);
    return alone;
}

std::vector<size_t> Ranks::owned(size_t items) const {
    std::vector<size_t> mine;
    for (size_t k = static_cast<size_t>(rank_); k < items; k += static_cast<size_t>(size_)) mine.push_back(k);
    return mine;
}

void Ranks::check() const {
#ifdef MRCS_WITH_MPI
    if (size_ == 1) return;
    Stopwatch time;
    int failed = size_;
    const std::string message = agree_on_failure(size_, size_, "", &failed);
    traffic_.seconds += time.seconds();
    if (failed != size_) throw RankFailure(message);
#endif
}

std::string Ranks::fail(const std::string& message) const {
#ifdef MRCS_WITH_MPI
    if (size_ == 1) return message;
    int failed = size_;
    return agree_on_failure(rank_, size_, message, &failed);
#else
    return message;
#endif
}

// Without MPI there is one rank and the collectives return at once.
void Ranks::gather_items([[maybe_unused]] size_t items, [[maybe_unused]] const std::function<size_t(size_t)>& bytes,
                         [[maybe_unused]] const std::function<void(size_t, char*)>& pack,
                         [[maybe_unused]] const std::function<void(size_t, const char*)>& unpack) const {
    check();
    if (size_ == 1) return;
#ifdef MRCS_WITH_MPI
    Stopwatch time;
    if (root()) {
        // One rank's items at a time: the root holds at most one rank's share twice.
        for (int from = 1; from < size_; ++from) {
            uint64_t total = 0;
            MPI_Recv(&total, 1, MPI_UINT64_T, from, 0, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
            std::vector<char> buffer(total);
            receive_bytes(buffer.data(), buffer.size(), from);
            size_t offset = 0;
            for (size_t k = static_cast<size_t>(from); k < items; k += static_cast<size_t>(size_)) {
                unpack(k, buffer.data() + offset);
                offset += bytes(k);
            }
            if (offset != total) throw Error("internal: rank " + std::to_string(from) + " sent a share of another size");
        }
    } else {
        const std::vector<size_t> mine = owned(items);
        uint64_t total = 0;
        for (size_t k : mine) total += bytes(k);
        std::vector<char> buffer(total);
        size_t offset = 0;
        for (size_t k : mine) {
            pack(k, buffer.data() + offset);
            offset += bytes(k);
        }
        MPI_Send(&total, 1, MPI_UINT64_T, 0, 0, MPI_COMM_WORLD);
        send_bytes(buffer.data(), buffer.size(), 0);
        traffic_.bytes_sent += sizeof total + total;
    }
    traffic_.seconds += time.seconds();
#endif
}

void Ranks::broadcast([[maybe_unused]] std::vector<char>& bytes) const {
    check();
    if (size_ == 1) return;
#ifdef MRCS_WITH_MPI
    Stopwatch time;
    uint64_t size = bytes.size();
    MPI_Bcast(&size, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
    bytes.resize(size);
    broadcast_bytes(bytes.data(), bytes.size(), 0);
    if (root()) traffic_.bytes_sent += (sizeof size + size) * static_cast<uint64_t>(size_ - 1);
    traffic_.seconds += time.seconds();
#endif
}

std::vector<std::string> Ranks::gather_strings(const std::string& text) const {
    std::vector<std::string> texts(static_cast<size_t>(size_));
    texts[static_cast<size_t>(rank_)] = text;
    std::vector<uint64_t> lengths(texts.size(), 0);
    lengths[static_cast<size_t>(rank_)] = text.size();
    // Lengths first (item k is rank k's), then the texts.
    gather_items(
        texts.size(), [](size_t) { return sizeof(uint64_t); },
        [&](size_t k, char* out) { std::memcpy(out, &lengths[k], sizeof(uint64_t)); },
        [&](size_t k, const char* in) { std::memcpy(&lengths[k], in, sizeof(uint64_t)); });
    gather_items(
        texts.size(), [&](size_t k) { return static_cast<size_t>(root() || k == static_cast<size_t>(rank_) ? lengths[k] : 0); },
        [&](size_t k, char* out) { std::memcpy(out, texts[k].data(), texts[k].size()); },
        [&](size_t k, const char* in) { texts[k].assign(in, lengths[k]); });
    if (!root()) texts.clear();
    return texts;
}

uint64_t Ranks::sum(uint64_t value) const {
    check();
    if (size_ == 1) return value;
    uint64_t total = value;
#ifdef MRCS_WITH_MPI
    Stopwatch time;
    MPI_Allreduce(&value, &total, 1, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
    traffic_.seconds += time.seconds();
    traffic_.bytes_sent += sizeof value;
#endif
    return total;
}

double Ranks::max(double value) const {
    check();
    if (size_ == 1) return value;
    double largest = value;
#ifdef MRCS_WITH_MPI
    Stopwatch time;
    MPI_Allreduce(&value, &largest, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
    traffic_.seconds += time.seconds();
    traffic_.bytes_sent += sizeof value;
#endif
    return largest;
}

}  // namespace mrcs
