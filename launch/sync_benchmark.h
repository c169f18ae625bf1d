// Gradient-sync bandwidth against a raw MPI_Allreduce of the same bytes, measured side by side.
//
// The trainer path is a whole GradientSync round on the store's real bucket plan: begin_backward,
// every trainable parameter reported ready in reverse order (as backward would, with no compute
// in between: each bucket but the last is scaled and handed to the reducer as it becomes ready),
// finish (the last bucket and the status agreement, then the wait for all of them). The raw
// path is one blocking MPI_Allreduce(SUM) over a contiguous buffer of the same trainable bytes.
// Rounds alternate between the two so machine noise hits both alike; the medians are compared.
// Collective: every rank must call it with the same arguments.
#pragma once

#include "core/tensor/parameter_store.h"
#include "dist/communicator.h"
#include "dist/gradient_sync.h"

#include <cstdint>

namespace up::launch {

struct SyncBandwidth {
  int64_t bytes = 0;  // trainable gradient bytes per round
  int buckets = 0;
  double trainer_seconds = 0.0;  // median of the GradientSync rounds
  double raw_seconds = 0.0;      // median of the raw MPI_Allreduce rounds
  double efficiency() const { return trainer_seconds > 0.0 ? raw_seconds / trainer_seconds : 0.0; }
};

// The store's gradients are overwritten (zeroed); call it outside a training step.
SyncBandwidth measure_sync_bandwidth(const dist::Communicator& comm, ParameterStore& store,
                                     dist::GradientSyncConfig config, int rounds);

}  // namespace up::launch
