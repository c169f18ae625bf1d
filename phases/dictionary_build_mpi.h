// MPI helpers shared by the two inputs of the distributed dictionary build (dictionary_build.cpp
// for pair .npz files and synthetic pairs, dictionary_build_shards.cpp for pair shards).
#pragma once

#include "dist/communicator.h"

#include <mpi.h>

#include <chrono>
#include <exception>
#include <numeric>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace up::dictionary_build {

inline double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Wall-clock laps of the build's stages.
class StageClock {
 public:
  void lap(double& slot) {
    slot = seconds_since(stage_);
    stage_ = std::chrono::steady_clock::now();
  }
  double total() const { return seconds_since(start_); }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), stage_ = start_;
};

// Runs `step` on every rank; if it threw on any rank, every rank throws (the failing rank its own
// message, the others a pointer to it). Keeps ranks out of collectives that others never reach.
template <typename Step>
void run_agreed(const dist::Communicator& comm, const char* what, Step step) {
  std::string error;
  try {
    step();
  } catch (const std::exception& e) {
    error = e.what();
  }
  const int32_t failed_rank = comm.allreduce<int32_t>(error.empty() ? comm.size() : comm.rank(), dist::ReduceOp::min);
  if (failed_rank == comm.size()) return;
  if (!error.empty()) throw std::runtime_error(error);
  throw std::runtime_error(std::string(what) + " failed on rank " + std::to_string(failed_rank));
}

// One contiguous MPI datatype of sizeof(T) bytes, for trivially copyable records.
template <typename T>
class RecordType {
  static_assert(std::is_trivially_copyable_v<T>, "records travel between ranks as bytes");

 public:
  RecordType() {
    MPI_Type_contiguous(static_cast<int>(sizeof(T)), MPI_BYTE, &type_);
    MPI_Type_commit(&type_);
  }
  ~RecordType() { MPI_Type_free(&type_); }
  RecordType(const RecordType&) = delete;
  RecordType& operator=(const RecordType&) = delete;
  MPI_Datatype get() const { return type_; }

 private:
  MPI_Datatype type_ = MPI_DATATYPE_NULL;
};

// Every rank's `mine`, concatenated in rank order, on every rank (root < 0) or on `root` only.
template <typename T>
std::vector<T> gather_records(const dist::Communicator& comm, const std::vector<T>& mine, int root = -1) {
  if (comm.size() == 1) return mine;
  const int count = static_cast<int>(mine.size());
  std::vector<int> counts(comm.size()), offsets(comm.size());
  if (root < 0) MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
  else MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, root, MPI_COMM_WORLD);
  std::exclusive_scan(counts.begin(), counts.end(), offsets.begin(), 0);
  const bool receives = root < 0 || comm.rank() == root;
  std::vector<T> all(receives ? offsets.back() + counts.back() : 0);
  const RecordType<T> type;
  if (root < 0)
    MPI_Allgatherv(mine.data(), count, type.get(), all.data(), counts.data(), offsets.data(), type.get(), MPI_COMM_WORLD);
  else
    MPI_Gatherv(mine.data(), count, type.get(), all.data(), counts.data(), offsets.data(), type.get(), root, MPI_COMM_WORLD);
  return all;
}

// send holds the records for rank 0, then those for rank 1, ...: send_counts[r] of them for rank r.
// *receive becomes what every rank sent here, concatenated in rank order (in its own memory when
// its capacity suffices: first touches of fresh pages are what costs in a VM).
template <typename T>
void exchange_records(const dist::Communicator& comm, const std::vector<T>& send, std::vector<int> send_counts,
                      std::vector<T>* receive) {
  const int ranks = comm.size();
  std::vector<int> send_offsets(ranks), receive_counts(ranks), receive_offsets(ranks);
  std::exclusive_scan(send_counts.begin(), send_counts.end(), send_offsets.begin(), 0);
  MPI_Alltoall(send_counts.data(), 1, MPI_INT, receive_counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
  std::exclusive_scan(receive_counts.begin(), receive_counts.end(), receive_offsets.begin(), 0);
  receive->resize(receive_offsets.back() + receive_counts.back());
  const RecordType<T> type;
  MPI_Alltoallv(send.data(), send_counts.data(), send_offsets.data(), type.get(), receive->data(), receive_counts.data(),
                receive_offsets.data(), type.get(), MPI_COMM_WORLD);
}

}  // namespace up::dictionary_build
