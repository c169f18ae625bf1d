// The communicator: a thin RAII layer over Open MPI's MPI_COMM_WORLD for data-parallel training.
//
// One Communicator per process. Constructing it initialises MPI (MPI_Init_thread, asking for
// MPI_THREAD_MULTIPLE so the watchdog thread may call MPI_Abort); destroying it finalises MPI.
// When the program was not started by an MPI launcher (no OMPI_/PMIX_/PMI_ rank variables in the
// environment), it is a single-process world of size 1 that never calls MPI: every collective is
// then the identity (or a copy), so training code has one path for 1 and N ranks.
//
// This header names no MPI type: only dist/communicator.cpp includes the MPI header. Collectives
// move contiguous spans of float, double, int32, int64, uint64 or uint8 (reductions), or of any
// trivially copyable record (moves: broadcast, gathers, all-to-alls; a record travels as its
// bytes). They are blocking, except iallreduce() which returns a Request to test() / wait() on.
// Errors keep Open MPI's default MPI_ERRORS_ARE_FATAL handler: a failed collective or a dead peer
// ends the whole job instead of leaving ranks waiting. Size mismatches are checked before any MPI
// call and throw std::invalid_argument naming the collective.
//
// A Communicator destroyed while an exception unwinds the stack does not finalise MPI: a rank
// that failed alone must not enter MPI_Finalize, which waits for ranks that are themselves
// waiting for it in a collective. main() then ends the job with end_job_after_error().
//
// duplicate() gives a second communicator over the same ranks (MPI_Comm_dup) whose collectives
// never match this one's: a background thread may reduce on it while the training thread runs
// its own collectives. What it is not: no sub-communicators, no fault tolerance (Open MPI 4.1 has
// no ULFM), no tags.
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <numeric>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace up::dist {

enum class ReduceOp { kSum, kMin, kMax };

// What travels: one of the numeric types MPI reduces, or a record of `bytes` bytes.
struct ElementType {
  enum class Kind { kFloat, kDouble, kInt32, kInt64, kUint64, kUint8, kRecord };
  Kind kind;
  size_t bytes;
};

template <typename T>
constexpr ElementType element_type() {
  static_assert(std::is_trivially_copyable_v<T>, "elements travel between ranks as bytes");
  using Kind = ElementType::Kind;
  if constexpr (std::is_same_v<T, float>) return {Kind::kFloat, sizeof(T)};
  else if constexpr (std::is_same_v<T, double>) return {Kind::kDouble, sizeof(T)};
  else if constexpr (std::is_same_v<T, int32_t>) return {Kind::kInt32, sizeof(T)};
  else if constexpr (std::is_same_v<T, int64_t>) return {Kind::kInt64, sizeof(T)};
  else if constexpr (std::is_same_v<T, uint64_t>) return {Kind::kUint64, sizeof(T)};
  else if constexpr (std::is_same_v<T, uint8_t>) return {Kind::kUint8, sizeof(T)};
  else return {Kind::kRecord, sizeof(T)};
}

template <typename T>
constexpr bool is_reducible = element_type<T>().kind != ElementType::Kind::kRecord;

// A pending non-blocking collective. Move-only; destroying an unfinished request waits for it
// (MPI forbids dropping a pending collective, and waiting keeps every rank in step), except while
// an exception unwinds the stack: the job is ending then, and the peers may never complete it.
class Request {
 public:
  Request();  // an already-complete request (single-process mode)
  Request(Request&& other) noexcept;
  Request& operator=(Request&& other) noexcept;
  Request(const Request&) = delete;
  Request& operator=(const Request&) = delete;
  ~Request();

  bool test();  // true when complete; also drives MPI progress
  void wait();
  bool done() const { return pending_ == nullptr; }

 private:
  friend class Communicator;
  struct Pending;  // the MPI_Request
  explicit Request(std::unique_ptr<Pending> pending);
  std::unique_ptr<Pending> pending_;  // null once complete
};

class Communicator {
 public:
  enum class Mode { kAutomatic, kForceMpi, kSingleProcess };

  // automatic: MPI when started by a launcher (mpirun), else single-process.
  // force_mpi: always initialise MPI (a singleton MPI world when started without mpirun).
  explicit Communicator(Mode mode = Mode::kAutomatic);
  ~Communicator();
  Communicator(const Communicator&) = delete;
  Communicator& operator=(const Communicator&) = delete;

  // Same ranks, separate collective stream. In single-process mode another world of one.
  std::unique_ptr<Communicator> duplicate() const;

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool is_root() const { return rank_ == 0; }
  bool uses_mpi() const { return mpi_ != nullptr; }
  // True when another thread may call MPI (watchdog abort) without undefined behaviour.
  bool thread_multiple() const { return thread_multiple_; }

  void barrier() const;
  // Non-blocking barrier: complete once every rank has called it (MPI_Ibarrier).
  Request ibarrier() const;

  template <typename T>
  void broadcast(std::span<T> data, int root = 0) const {
    check_root(root, "broadcast");
    if (uses_mpi() && !data.empty()) broadcast_elements(data.data(), data.size(), element_type<T>(), root);
  }

  // In place: every rank ends with op over all ranks' `data`.
  template <typename T>
  void allreduce(std::span<T> data, ReduceOp op) const {
    static_assert(is_reducible<T>, "allreduce: records cannot be reduced");
    if (uses_mpi() && !data.empty()) allreduce_elements(data.data(), data.size(), element_type<T>(), op);
  }

  template <typename T>
  T allreduce(T value, ReduceOp op) const {
    allreduce(std::span<T>(&value, 1), op);
    return value;
  }

  // Non-blocking in-place all-reduce; `data` must stay alive and untouched until the request is
  // complete. Every rank must start its non-blocking collectives in the same order.
  Request iallreduce(std::span<float> data, ReduceOp op) const;

  // send (n) -> received (size * n): block r of `received` is rank r's `send`.
  template <typename T>
  void allgather(std::span<const T> send, std::span<T> received) const {
    if (received.size() != send.size() * static_cast<size_t>(size_))
      throw std::invalid_argument("Communicator::allgather: received has " + std::to_string(received.size()) +
                                  " elements, expected world size " + std::to_string(size_) + " x send " +
                                  std::to_string(send.size()));
    if (!uses_mpi()) return copy_elements(send, received);
    allgather_elements(send.data(), received.data(), send.size(), element_type<T>());
  }

  // send (size * n) -> received (size * n): block r of `send` goes to rank r, block r of
  // `received` came from rank r.
  template <typename T>
  void alltoall(std::span<const T> send, std::span<T> received) const {
    if (send.size() != received.size() || send.size() % static_cast<size_t>(size_) != 0)
      throw std::invalid_argument("Communicator::alltoall: send has " + std::to_string(send.size()) + " and received " +
                                  std::to_string(received.size()) +
                                  " elements; both must be equal and a multiple of the world size " +
                                  std::to_string(size_));
    if (!uses_mpi()) return copy_elements(send, received);
    alltoall_elements(send.data(), received.data(), send.size() / static_cast<size_t>(size_), element_type<T>());
  }

  // Every rank's `mine` (any length), concatenated in rank order, on every rank.
  template <typename T>
  std::vector<T> allgatherv(std::span<const T> mine) const {
    return gatherv_to(mine, /*root=*/-1);
  }

  // Every rank's `mine` (any length), concatenated in rank order, on `root`; empty elsewhere.
  template <typename T>
  std::vector<T> gatherv(std::span<const T> mine, int root = 0) const {
    check_root(root, "gatherv");
    return gatherv_to(mine, root);
  }

  // `send` holds the records for rank 0, then those for rank 1, ...: send_counts[r] of them for
  // rank r. *received becomes what every rank sent here, concatenated in rank order (in its own
  // memory when its capacity suffices: first touches of fresh pages are what costs in a VM).
  template <typename T>
  void alltoallv(std::span<const T> send, std::span<const int> send_counts, std::vector<T>* received) const {
    if (send_counts.size() != static_cast<size_t>(size_) ||
        std::accumulate(send_counts.begin(), send_counts.end(), int64_t{0}) != static_cast<int64_t>(send.size()))
      throw std::invalid_argument("Communicator::alltoallv: " + std::to_string(send_counts.size()) +
                                  " send counts for a world of " + std::to_string(size_) + " do not add up to " +
                                  std::to_string(send.size()) + " records");
    if (!uses_mpi()) return received->assign(send.begin(), send.end());
    std::vector<int> receive_counts(size_);
    alltoall(send_counts, std::span<int>(receive_counts));
    received->resize(checked_total(receive_counts, "alltoallv"));
    alltoallv_elements(send.data(), send_counts.data(), received->data(), receive_counts.data(), element_type<T>());
  }

  // Lets MPI advance pending non-blocking collectives without touching their requests (an
  // MPI_Iprobe on a private duplicate of the world). Safe from a second thread when
  // thread_multiple(); this is what dist/progress_thread.h calls.
  void drive_progress() const;

  // Ends every rank of the job (MPI_Abort) after printing `message` to stderr; never returns.
  // Safe to call from any thread. In single-process mode it exits the process with `code`.
  [[noreturn]] void abort(int code, const std::string& message) const;

 private:
  struct Mpi;  // the MPI side: communicators this object owns or uses
  struct Duplicate {};
  Communicator(Duplicate, const Communicator& of);

  template <typename T>
  std::vector<T> gatherv_to(std::span<const T> mine, int root) const {
    if (!uses_mpi()) return std::vector<T>(mine.begin(), mine.end());
    std::vector<int> counts(size_);
    const int count = checked_count(mine.size(), "gatherv");
    allgather(std::span<const int>(&count, 1), std::span<int>(counts));
    const bool receives = root < 0 || rank_ == root;
    std::vector<T> all(receives ? checked_total(counts, "gatherv") : 0);
    gatherv_elements(mine.data(), all.data(), counts.data(), element_type<T>(), root);
    return all;
  }

  void broadcast_elements(void* data, size_t count, ElementType type, int root) const;
  void allreduce_elements(void* data, size_t count, ElementType type, ReduceOp op) const;
  void allgather_elements(const void* send, void* received, size_t count, ElementType type) const;
  void alltoall_elements(const void* send, void* received, size_t block, ElementType type) const;
  // root < 0: every rank receives. counts[r] elements from rank r.
  void gatherv_elements(const void* send, void* received, const int* counts, ElementType type, int root) const;
  void alltoallv_elements(const void* send, const int* send_counts, void* received, const int* receive_counts,
                          ElementType type) const;

  static int checked_count(size_t count, const char* what);
  static size_t checked_total(std::span<const int> counts, const char* what);
  void check_root(int root, const char* what) const;
  template <typename T>
  static void copy_elements(std::span<const T> from, std::span<T> to) {
    std::copy(from.begin(), from.end(), to.begin());
  }

  int rank_ = 0;
  int size_ = 1;
  bool thread_multiple_ = false;
  int uncaught_at_construction_ = 0;  // std::uncaught_exceptions(): is the destructor unwinding?
  std::unique_ptr<Mpi> mpi_;          // null in single-process mode: no MPI call is ever made
};

// True when the environment says this process was started by an MPI launcher.
bool started_by_mpi_launcher();

// What main() does with an exception that escaped a command: prints
//   "uniplanner: error: rank R of N: MESSAGE"   (or "uniplanner: error: MESSAGE" in a world of one)
// to stderr, and returns the exit code 1 once every rank has failed too (an error that all ranks
// agreed on, e.g. through dist/agreed_step.h, ends the job cleanly). A rank that failed while its
// peers did not follow within peer_wait_seconds ends the whole job with MPI_Abort, so no rank
// waits in a collective for one that is gone.
int end_job_after_error(const std::string& message, double peer_wait_seconds = 3.0);

}  // namespace up::dist
