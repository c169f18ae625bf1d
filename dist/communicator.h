// The communicator: a thin RAII layer over Open MPI's MPI_COMM_WORLD for data-parallel training.
//
// One Communicator per process. Constructing it initialises MPI (MPI_Init_thread, asking for
// MPI_THREAD_MULTIPLE so the watchdog thread may call MPI_Abort); destroying it finalises MPI.
// When the program was not started by an MPI launcher (no OMPI_/PMIX_/PMI_ rank variables in the
// environment), it is a single-process world of size 1 that never calls MPI: every collective is
// then the identity (or a copy), so training code has one path for 1 and N ranks.
//
// All collectives work on contiguous spans of float, double, int32, int64, uint64 or uint8 and are
// blocking, except iallreduce() which returns a Request to test() / wait() on. Errors keep Open
// MPI's default MPI_ERRORS_ARE_FATAL handler: a failed collective or a dead peer ends the whole
// job instead of leaving ranks waiting. Size mismatches are checked before any MPI call and
// throw std::invalid_argument naming the collective.
//
// duplicate() gives a second communicator over the same ranks (MPI_Comm_dup) whose collectives
// never match this one's: a background thread may reduce on it while the training thread runs
// its own collectives. What it is not: no sub-communicators, no fault tolerance (Open MPI 4.1 has
// no ULFM), no tags.
#pragma once

#include <mpi.h>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace up::dist {

enum class ReduceOp { sum, min, max };

// The MPI datatype of a supported element type (compile error for anything else).
template <typename T>
MPI_Datatype mpi_datatype() {
  if constexpr (std::is_same_v<T, float>) return MPI_FLOAT;
  else if constexpr (std::is_same_v<T, double>) return MPI_DOUBLE;
  else if constexpr (std::is_same_v<T, int32_t>) return MPI_INT32_T;
  else if constexpr (std::is_same_v<T, int64_t>) return MPI_INT64_T;
  else if constexpr (std::is_same_v<T, uint64_t>) return MPI_UINT64_T;
  else if constexpr (std::is_same_v<T, uint8_t>) return MPI_UINT8_T;
  else static_assert(!sizeof(T), "mpi_datatype: unsupported element type");
}

MPI_Op mpi_op(ReduceOp op);

// A pending non-blocking collective. Move-only; destroying an unfinished request waits for it
// (MPI forbids dropping a pending collective, and waiting keeps every rank in step).
class Request {
 public:
  Request() = default;  // an already-complete request (single-process mode)
  explicit Request(MPI_Request request) : request_(request) {}
  Request(Request&& other) noexcept;
  Request& operator=(Request&& other) noexcept;
  Request(const Request&) = delete;
  Request& operator=(const Request&) = delete;
  ~Request();

  bool test();  // true when complete; also drives MPI progress
  void wait();
  bool done() const { return request_ == MPI_REQUEST_NULL; }

 private:
  MPI_Request request_ = MPI_REQUEST_NULL;
};

class Communicator {
 public:
  enum class Mode { automatic, force_mpi, single_process };

  // automatic: MPI when started by a launcher (mpirun), else single-process.
  // force_mpi: always initialise MPI (a singleton MPI world when started without mpirun).
  explicit Communicator(Mode mode = Mode::automatic);
  ~Communicator();
  Communicator(const Communicator&) = delete;
  Communicator& operator=(const Communicator&) = delete;

  // Same ranks, separate collective stream. In single-process mode another world of one.
  std::unique_ptr<Communicator> duplicate() const;

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool is_root() const { return rank_ == 0; }
  bool uses_mpi() const { return uses_mpi_; }
  // True when another thread may call MPI (watchdog abort) without undefined behaviour.
  bool thread_multiple() const { return thread_multiple_; }

  void barrier() const;
  // Non-blocking barrier: complete once every rank has called it (MPI_Ibarrier).
  Request ibarrier() const;

  template <typename T>
  void broadcast(std::span<T> data, int root = 0) const {
    check_root(root, "broadcast");
    if (!uses_mpi_ || data.empty()) return;
    MPI_Bcast(data.data(), checked_count(data.size(), "broadcast"), mpi_datatype<T>(), root,
              comm_);
  }

  // In place: every rank ends with op over all ranks' `data`.
  template <typename T>
  void allreduce(std::span<T> data, ReduceOp op) const {
    if (!uses_mpi_ || data.empty()) return;
    MPI_Allreduce(MPI_IN_PLACE, data.data(), checked_count(data.size(), "allreduce"),
                  mpi_datatype<T>(), mpi_op(op), comm_);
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
      throw std::invalid_argument("Communicator::allgather: received has " +
                                  std::to_string(received.size()) + " elements, expected world size " +
                                  std::to_string(size_) + " x send " + std::to_string(send.size()));
    if (!uses_mpi_) return copy_elements(send, received);
    MPI_Allgather(send.data(), checked_count(send.size(), "allgather"), mpi_datatype<T>(),
                  received.data(), checked_count(send.size(), "allgather"), mpi_datatype<T>(),
                  comm_);
  }

  // send (size * n) -> received (size * n): block r of `send` goes to rank r, block r of
  // `received` came from rank r.
  template <typename T>
  void alltoall(std::span<const T> send, std::span<T> received) const {
    if (send.size() != received.size() || send.size() % static_cast<size_t>(size_) != 0)
      throw std::invalid_argument("Communicator::alltoall: send has " + std::to_string(send.size()) +
                                  " and received " + std::to_string(received.size()) +
                                  " elements; both must be equal and a multiple of the world size " +
                                  std::to_string(size_));
    if (!uses_mpi_) return copy_elements(send, received);
    const int block = checked_count(send.size() / static_cast<size_t>(size_), "alltoall");
    MPI_Alltoall(send.data(), block, mpi_datatype<T>(), received.data(), block, mpi_datatype<T>(),
                 comm_);
  }

  // Lets MPI advance pending non-blocking collectives without touching their requests (an
  // MPI_Iprobe on a private duplicate of the world). Safe from a second thread when
  // thread_multiple(); this is what dist/progress_thread.h calls.
  void drive_progress() const;

  // Ends every rank of the job (MPI_Abort) after printing `message` to stderr; never returns.
  // Safe to call from any thread. In single-process mode it exits the process with `code`.
  [[noreturn]] void abort(int code, const std::string& message) const;

 private:
  struct Duplicate {};
  Communicator(Duplicate, const Communicator& of);
  static int checked_count(size_t count, const char* what);
  void check_root(int root, const char* what) const;
  template <typename T>
  static void copy_elements(std::span<const T> from, std::span<T> to) {
    std::copy(from.begin(), from.end(), to.begin());
  }

  int rank_ = 0;
  int size_ = 1;
  bool uses_mpi_ = false;
  bool owns_mpi_ = false;  // false when MPI was initialised before us: then we do not finalise
  bool thread_multiple_ = false;
  MPI_Comm comm_ = MPI_COMM_WORLD;           // every collective runs here
  MPI_Comm progress_comm_ = MPI_COMM_NULL;  // only probed, never sent on
  bool owns_comm_ = false;                  // comm_ is a duplicate we must free
};

// True when the environment says this process was started by an MPI launcher.
bool started_by_mpi_launcher();

}  // namespace up::dist
