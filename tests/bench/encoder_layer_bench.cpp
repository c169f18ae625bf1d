// Benchmark driver (not a test): one TransformerEncoderLayer forward + backward step at
// GameFormer's encoder shape, timed in process CPU time. Built and run by
// encoder_layer_vs_torch.sh next to the equivalent torch.nn script.
//   usage: encoder_layer_bench BATCH TOKENS D_MODEL HEADS FFN STEPS
#include "core/nn/transformer_encoder_layer.h"
#include "core/tensor/allocation_policy.h"

#include <cstdio>
#include <cstdlib>
#include <ctime>

namespace {

double cpu_seconds() {
  timespec now;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 7) {
    std::fprintf(stderr, "usage: %s BATCH TOKENS D_MODEL HEADS FFN STEPS\n", argv[0]);
    return 2;
  }
  const int64_t batch = std::atol(argv[1]), tokens = std::atol(argv[2]), d = std::atol(argv[3]);
  const int64_t heads = std::atol(argv[4]), ffn = std::atol(argv[5]), steps = std::atol(argv[6]);
  up::keep_freed_memory_for_reuse();
  up::ParameterStore store;
  up::Rng rng(1);
  up::TransformerEncoderLayer layer(store, "layer", {.d_model = d, .num_heads = heads, .dim_feedforward = ffn}, rng);
  up::Tensor x({batch, tokens, d});
  for (int64_t i = 0; i < x.numel(); ++i) x[i] = rng.uniform(-1.0f, 1.0f);
  up::Mask mask({batch, tokens});  // the last 15% of the tokens are padding
  for (int64_t b = 0; b < batch; ++b)
    for (int64_t t = tokens * 85 / 100; t < tokens; ++t) mask.set(b * tokens + t, true);
  const up::Tensor dy(x.shape(), 0.01f);
  double elapsed = 0.0;
  for (int64_t step = 0; step <= steps; ++step) {  // step 0 warms up
    const double start = cpu_seconds();
    up::TransformerEncoderLayerCache cache;
    layer.forward(x, mask, {}, &cache);
    store.zero_grad();
    layer.backward(dy, cache, true);
    if (step > 0) elapsed += cpu_seconds() - start;
  }
  std::printf("ms_per_step=%.2f\n", 1e3 * elapsed / static_cast<double>(steps));
  return 0;
}
