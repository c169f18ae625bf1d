#include "dist/communicator.h"

#include <mpi.h>

#include <chrono>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <thread>
#include <utility>

namespace up::dist {

struct Request::Pending {
  MPI_Request request = MPI_REQUEST_NULL;
};

struct Communicator::Mpi {
  MPI_Comm comm = MPI_COMM_WORLD;          // every collective runs here
  MPI_Comm progress_comm = MPI_COMM_NULL;  // only probed, never sent on
  bool owns_comm = false;                  // comm is a duplicate we must free
  bool owns_mpi = false;                   // false when MPI was initialised before us: then we do not finalise
};

namespace {

// Only end_job_after_error's barrier runs here, so it never matches a collective a peer is in.
MPI_Comm failure_comm = MPI_COMM_NULL;
// True once a Communicator in MPI mode exists: before that (single-process mode) no MPI call is made.
bool mpi_in_use = false;

bool mpi_is_running() {
  int initialised = 0, finalised = 0;
  MPI_Initialized(&initialised);
  MPI_Finalized(&finalised);
  return initialised && !finalised;
}

MPI_Op mpi_op(ReduceOp op) {
  switch (op) {
    case ReduceOp::kSum: return MPI_SUM;
    case ReduceOp::kMin: return MPI_MIN;
    case ReduceOp::kMax: return MPI_MAX;
  }
  throw std::invalid_argument("mpi_op: unknown ReduceOp");
}

// A committed MPI datatype for one element; records are contiguous runs of bytes, freed on scope exit.
class Datatype {
 public:
  explicit Datatype(ElementType type) {
    using Kind = ElementType::Kind;
    switch (type.kind) {
      case Kind::kFloat: type_ = MPI_FLOAT; return;
      case Kind::kDouble: type_ = MPI_DOUBLE; return;
      case Kind::kInt32: type_ = MPI_INT32_T; return;
      case Kind::kInt64: type_ = MPI_INT64_T; return;
      case Kind::kUint64: type_ = MPI_UINT64_T; return;
      case Kind::kUint8: type_ = MPI_UINT8_T; return;
      case Kind::kRecord: break;
    }
    if (type.bytes > static_cast<size_t>(INT_MAX))
      throw std::invalid_argument("Communicator: a record of " + std::to_string(type.bytes) + " bytes is too large");
    MPI_Type_contiguous(static_cast<int>(type.bytes), MPI_BYTE, &type_);
    MPI_Type_commit(&type_);
    owned_ = true;
  }
  ~Datatype() {
    if (owned_) MPI_Type_free(&type_);
  }
  Datatype(const Datatype&) = delete;
  Datatype& operator=(const Datatype&) = delete;
  MPI_Datatype get() const { return type_; }

 private:
  MPI_Datatype type_ = MPI_DATATYPE_NULL;
  bool owned_ = false;
};

std::vector<int> exclusive_offsets(const int* counts, int ranks) {
  std::vector<int> offsets(ranks);
  std::exclusive_scan(counts, counts + ranks, offsets.begin(), 0);
  return offsets;
}

}  // namespace

bool started_by_mpi_launcher() {
  // Open MPI's mpirun sets OMPI_COMM_WORLD_SIZE; PMIx and PMI launchers (srun, hydra) set these.
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(name) != nullptr) return true;
  return false;
}

// ---------------------------------------------------------------------------------------------
// Request
// ---------------------------------------------------------------------------------------------
Request::Request() = default;
Request::Request(std::unique_ptr<Pending> pending) : pending_(std::move(pending)) {}
Request::Request(Request&& other) noexcept : pending_(std::move(other.pending_)) {}

Request& Request::operator=(Request&& other) noexcept {
  if (this != &other) {
    wait();
    pending_ = std::move(other.pending_);
  }
  return *this;
}

Request::~Request() {
  if (std::uncaught_exceptions() == 0) wait();
}

bool Request::test() {
  if (!pending_) return true;
  int flag = 0;
  MPI_Test(&pending_->request, &flag, MPI_STATUS_IGNORE);
  if (flag != 0) pending_.reset();
  return flag != 0;
}

void Request::wait() {
  if (!pending_) return;
  MPI_Wait(&pending_->request, MPI_STATUS_IGNORE);
  pending_.reset();
}

// ---------------------------------------------------------------------------------------------
// Communicator: life cycle
// ---------------------------------------------------------------------------------------------
Communicator::Communicator(Mode mode) : uncaught_at_construction_(std::uncaught_exceptions()) {
  if (mode == Mode::kSingleProcess || (mode == Mode::kAutomatic && !started_by_mpi_launcher())) {
    thread_multiple_ = true;  // nothing to protect: no MPI calls are ever made
    return;
  }
  mpi_ = std::make_unique<Mpi>();
  mpi_in_use = true;
  int initialised = 0;
  MPI_Initialized(&initialised);
  int provided = MPI_THREAD_SINGLE;
  if (initialised) {
    MPI_Query_thread(&provided);
  } else {
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_MULTIPLE, &provided);
    mpi_->owns_mpi = true;
  }
  thread_multiple_ = provided == MPI_THREAD_MULTIPLE;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  MPI_Comm_dup(MPI_COMM_WORLD, &mpi_->progress_comm);
  if (failure_comm == MPI_COMM_NULL) MPI_Comm_dup(MPI_COMM_WORLD, &failure_comm);
}

Communicator::Communicator(Duplicate, const Communicator& of)
    : rank_(of.rank_),
      size_(of.size_),
      thread_multiple_(of.thread_multiple_),
      uncaught_at_construction_(std::uncaught_exceptions()) {
  if (!of.uses_mpi()) return;
  mpi_ = std::make_unique<Mpi>();
  MPI_Comm_dup(of.mpi_->comm, &mpi_->comm);
  mpi_->owns_comm = true;
  MPI_Comm_dup(of.mpi_->comm, &mpi_->progress_comm);
}

std::unique_ptr<Communicator> Communicator::duplicate() const {
  return std::unique_ptr<Communicator>(new Communicator(Duplicate{}, *this));
}

Communicator::~Communicator() {
  if (!uses_mpi() || !mpi_is_running()) return;
  // Unwinding: this rank may have failed alone. MPI stays up for end_job_after_error().
  if (std::uncaught_exceptions() > uncaught_at_construction_) return;
  if (mpi_->progress_comm != MPI_COMM_NULL) MPI_Comm_free(&mpi_->progress_comm);
  if (mpi_->owns_comm) MPI_Comm_free(&mpi_->comm);
  if (!mpi_->owns_mpi) return;
  if (failure_comm != MPI_COMM_NULL) MPI_Comm_free(&failure_comm);
  MPI_Finalize();
}

namespace {

void print_error(const std::string& message, int rank, int size) {
  if (size == 1) std::fprintf(stderr, "uniplanner: error: %s\n", message.c_str());
  else std::fprintf(stderr, "uniplanner: error: rank %d of %d: %s\n", rank, size, message.c_str());
  std::fflush(stderr);
}

// True when every rank reaches this barrier (on failure_comm, which nothing else uses) in time.
bool every_rank_arrives_within(double seconds) {
  if (failure_comm == MPI_COMM_NULL) return false;
  MPI_Request arrived = MPI_REQUEST_NULL;
  MPI_Ibarrier(failure_comm, &arrived);
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  int flag = 0;
  while (MPI_Test(&arrived, &flag, MPI_STATUS_IGNORE) == MPI_SUCCESS && !flag &&
         std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  return flag != 0;
}

}  // namespace

int end_job_after_error(const std::string& message, double peer_wait_seconds) {
  if (!mpi_in_use || !mpi_is_running()) {
    print_error(message, 0, 1);
    return 1;
  }
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  print_error(message, rank, size);
  if (size > 1 && !every_rank_arrives_within(peer_wait_seconds)) MPI_Abort(MPI_COMM_WORLD, 1);
  MPI_Finalize();
  return 1;
}

// ---------------------------------------------------------------------------------------------
// Communicator: collectives
// ---------------------------------------------------------------------------------------------
void Communicator::barrier() const {
  if (uses_mpi()) MPI_Barrier(mpi_->comm);
}

Request Communicator::ibarrier() const {
  if (!uses_mpi()) return Request();
  auto pending = std::make_unique<Request::Pending>();
  MPI_Ibarrier(mpi_->comm, &pending->request);
  return Request(std::move(pending));
}

Request Communicator::iallreduce(std::span<float> data, ReduceOp op) const {
  if (!uses_mpi() || data.empty()) return Request();
  auto pending = std::make_unique<Request::Pending>();
  MPI_Iallreduce(MPI_IN_PLACE, data.data(), checked_count(data.size(), "iallreduce"), MPI_FLOAT, mpi_op(op), mpi_->comm,
                 &pending->request);
  return Request(std::move(pending));
}

void Communicator::broadcast_elements(void* data, size_t count, ElementType type, int root) const {
  const Datatype datatype(type);
  MPI_Bcast(data, checked_count(count, "broadcast"), datatype.get(), root, mpi_->comm);
}

void Communicator::allreduce_elements(void* data, size_t count, ElementType type, ReduceOp op) const {
  const Datatype datatype(type);
  MPI_Allreduce(MPI_IN_PLACE, data, checked_count(count, "allreduce"), datatype.get(), mpi_op(op), mpi_->comm);
}

void Communicator::allgather_elements(const void* send, void* received, size_t count, ElementType type) const {
  const Datatype datatype(type);
  const int n = checked_count(count, "allgather");
  MPI_Allgather(send, n, datatype.get(), received, n, datatype.get(), mpi_->comm);
}

void Communicator::alltoall_elements(const void* send, void* received, size_t block, ElementType type) const {
  const Datatype datatype(type);
  const int n = checked_count(block, "alltoall");
  MPI_Alltoall(send, n, datatype.get(), received, n, datatype.get(), mpi_->comm);
}

void Communicator::gatherv_elements(const void* send, void* received, const int* counts, ElementType type,
                                    int root) const {
  const Datatype datatype(type);
  const std::vector<int> offsets = exclusive_offsets(counts, size_);
  if (root < 0)
    MPI_Allgatherv(send, counts[rank_], datatype.get(), received, counts, offsets.data(), datatype.get(), mpi_->comm);
  else
    MPI_Gatherv(send, counts[rank_], datatype.get(), received, counts, offsets.data(), datatype.get(), root,
                mpi_->comm);
}

void Communicator::alltoallv_elements(const void* send, const int* send_counts, void* received,
                                      const int* receive_counts, ElementType type) const {
  const Datatype datatype(type);
  const std::vector<int> send_offsets = exclusive_offsets(send_counts, size_);
  const std::vector<int> receive_offsets = exclusive_offsets(receive_counts, size_);
  MPI_Alltoallv(send, send_counts, send_offsets.data(), datatype.get(), received, receive_counts,
                receive_offsets.data(), datatype.get(), mpi_->comm);
}

void Communicator::drive_progress() const {
  if (!uses_mpi()) return;
  int flag = 0;
  MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, mpi_->progress_comm, &flag, MPI_STATUS_IGNORE);
}

void Communicator::abort(int code, const std::string& message) const {
  std::fprintf(stderr, "%s\n", message.c_str());
  std::fflush(stderr);
  if (uses_mpi()) MPI_Abort(MPI_COMM_WORLD, code);
  std::_Exit(code);
}

// ---------------------------------------------------------------------------------------------
// Argument checks
// ---------------------------------------------------------------------------------------------
int Communicator::checked_count(size_t count, const char* what) {
  if (count > static_cast<size_t>(INT_MAX))
    throw std::invalid_argument(std::string("Communicator::") + what + ": " + std::to_string(count) +
                                " elements exceed MPI's int count limit; split the buffer");
  return static_cast<int>(count);
}

size_t Communicator::checked_total(std::span<const int> counts, const char* what) {
  const int64_t total = std::accumulate(counts.begin(), counts.end(), int64_t{0});
  return static_cast<size_t>(checked_count(static_cast<size_t>(total), what));  // offsets are ints too
}

void Communicator::check_root(int root, const char* what) const {
  if (root < 0 || root >= size_)
    throw std::invalid_argument(std::string("Communicator::") + what + ": root " + std::to_string(root) +
                                " is outside the world of size " + std::to_string(size_));
}

}  // namespace up::dist
