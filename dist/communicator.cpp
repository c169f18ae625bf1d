#include "dist/communicator.h"

#include <climits>
#include <cstdio>
#include <cstdlib>
#include <utility>

namespace up::dist {

bool started_by_mpi_launcher() {
  // Open MPI's mpirun sets OMPI_COMM_WORLD_SIZE; PMIx and PMI launchers (srun, hydra) set these.
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(name) != nullptr) return true;
  return false;
}

MPI_Op mpi_op(ReduceOp op) {
  switch (op) {
    case ReduceOp::sum: return MPI_SUM;
    case ReduceOp::min: return MPI_MIN;
    case ReduceOp::max: return MPI_MAX;
  }
  throw std::invalid_argument("mpi_op: unknown ReduceOp");
}

// ---------------------------------------------------------------------------------------------
// Request
// ---------------------------------------------------------------------------------------------
Request::Request(Request&& other) noexcept : request_(std::exchange(other.request_, MPI_REQUEST_NULL)) {}

Request& Request::operator=(Request&& other) noexcept {
  if (this != &other) {
    wait();
    request_ = std::exchange(other.request_, MPI_REQUEST_NULL);
  }
  return *this;
}

Request::~Request() { wait(); }

bool Request::test() {
  if (request_ == MPI_REQUEST_NULL) return true;
  int flag = 0;
  MPI_Test(&request_, &flag, MPI_STATUS_IGNORE);  // sets request_ to MPI_REQUEST_NULL when done
  return flag != 0;
}

void Request::wait() {
  if (request_ != MPI_REQUEST_NULL) MPI_Wait(&request_, MPI_STATUS_IGNORE);
}

// ---------------------------------------------------------------------------------------------
// Communicator
// ---------------------------------------------------------------------------------------------
Communicator::Communicator(Mode mode) {
  uses_mpi_ = mode == Mode::force_mpi || (mode == Mode::automatic && started_by_mpi_launcher());
  if (!uses_mpi_) {
    thread_multiple_ = true;  // nothing to protect: no MPI calls are ever made
    return;
  }
  int initialised = 0;
  MPI_Initialized(&initialised);
  int provided = MPI_THREAD_SINGLE;
  if (initialised) {
    MPI_Query_thread(&provided);
  } else {
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_MULTIPLE, &provided);
    owns_mpi_ = true;
  }
  thread_multiple_ = provided == MPI_THREAD_MULTIPLE;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  MPI_Comm_dup(MPI_COMM_WORLD, &progress_comm_);
}

Communicator::Communicator(Duplicate, const Communicator& of)
    : rank_(of.rank_), size_(of.size_), uses_mpi_(of.uses_mpi_), thread_multiple_(of.thread_multiple_) {
  if (!uses_mpi_) return;
  MPI_Comm_dup(of.comm_, &comm_);
  owns_comm_ = true;
  MPI_Comm_dup(of.comm_, &progress_comm_);
}

std::unique_ptr<Communicator> Communicator::duplicate() const {
  return std::unique_ptr<Communicator>(new Communicator(Duplicate{}, *this));
}

Communicator::~Communicator() {
  if (!uses_mpi_) return;
  int finalised = 0;
  MPI_Finalized(&finalised);
  if (finalised) return;
  if (progress_comm_ != MPI_COMM_NULL) MPI_Comm_free(&progress_comm_);
  if (owns_comm_) MPI_Comm_free(&comm_);
  if (owns_mpi_) MPI_Finalize();
}

void Communicator::barrier() const {
  if (uses_mpi_) MPI_Barrier(comm_);
}

Request Communicator::ibarrier() const {
  if (!uses_mpi_) return Request();
  MPI_Request request = MPI_REQUEST_NULL;
  MPI_Ibarrier(comm_, &request);
  return Request(request);
}

Request Communicator::iallreduce(std::span<float> data, ReduceOp op) const {
  if (!uses_mpi_ || data.empty()) return Request();
  MPI_Request request = MPI_REQUEST_NULL;
  MPI_Iallreduce(MPI_IN_PLACE, data.data(), checked_count(data.size(), "iallreduce"), MPI_FLOAT,
                 mpi_op(op), comm_, &request);
  return Request(request);
}

void Communicator::drive_progress() const {
  if (!uses_mpi_) return;
  int flag = 0;
  MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, progress_comm_, &flag, MPI_STATUS_IGNORE);
}

void Communicator::abort(int code, const std::string& message) const {
  std::fprintf(stderr, "%s\n", message.c_str());
  std::fflush(stderr);
  if (uses_mpi_) MPI_Abort(MPI_COMM_WORLD, code);
  std::_Exit(code);
}

int Communicator::checked_count(size_t count, const char* what) {
  if (count > static_cast<size_t>(INT_MAX))
    throw std::invalid_argument(std::string("Communicator::") + what + ": " + std::to_string(count) +
                                " elements exceed MPI's int count limit; split the buffer");
  return static_cast<int>(count);
}

void Communicator::check_root(int root, const char* what) const {
  if (root < 0 || root >= size_)
    throw std::invalid_argument(std::string("Communicator::") + what + ": root " +
                                std::to_string(root) + " is outside the world of size " +
                                std::to_string(size_));
}

}  // namespace up::dist
