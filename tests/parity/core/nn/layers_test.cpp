// Parity of the native layers and losses with PyTorch (tests/reference/layers_reference.py):
// every case runs on the committed goldens (tests/reference/golden/layers/), and once more on a
// live re-run of the script when torch is importable. Machinery: tests/common/golden.h.
#include "core/model/gmm_loss.h"
#include "core/nn/activations.h"
#include "core/nn/embedding.h"
#include "core/nn/layer_norm.h"
#include "core/nn/linear.h"
#include "core/nn/multihead_attention.h"
#include "core/nn/pooling.h"
#include "core/nn/softmax.h"
#include "core/nn/transformer_encoder_layer.h"
#include "core/tensor/tensor_ops.h"
#include "tests/common/golden.h"

#include <gtest/gtest.h>

namespace up {
namespace {

namespace fs = std::filesystem;
using testing::compare;
using testing::compare_parameter_grads;
using testing::Golden;
using testing::kGradientTolerance;
using testing::kOutputTolerance;
using testing::ParityCase;

Golden load_case(const fs::path& dir, const std::string& name) { return Golden::load(dir / (name + ".safetensors")); }

void check_linear(const fs::path& dir) {
  const Golden golden = load_case(dir, "linear");
  ParameterStore store;
  Rng rng(0);
  Linear linear(
      store, "fc",
      {.in_features = golden.metadata_int("in_features"), .out_features = golden.metadata_int("out_features")}, rng);
  golden.load_parameters(store, "fc");
  LinearCache cache;
  EXPECT_TRUE(compare("y", linear.forward(golden.input("x"), &cache), golden.output("y"), kOutputTolerance));
  const Tensor dx = linear.backward(golden.grad_output("y"), cache, true);
  EXPECT_TRUE(compare("dx", dx, golden.grad_input("x"), kGradientTolerance));
  EXPECT_TRUE(compare_parameter_grads(store, "fc", golden));
}

// A parameter-free x -> y case: forward(golden, cache) on input.x (plus whatever else the case
// reads from its golden), backward from grad_output.y, compared with output.y and grad_input.x.
template <typename Cache, typename Forward, typename Backward>
void check_unary(const fs::path& dir, const std::string& name, Forward forward, Backward backward) {
  const Golden golden = load_case(dir, name);
  Cache cache;
  EXPECT_TRUE(compare("y", forward(golden, &cache), golden.output("y"), kOutputTolerance));
  EXPECT_TRUE(compare("dx", backward(golden.grad_output("y"), cache), golden.grad_input("x"), kGradientTolerance));
}

void check_activation(const fs::path& dir, Activation kind) {
  check_unary<ActivationCache>(
      dir, "activation_" + std::string(activation_name(kind)),
      [kind](const Golden& g, ActivationCache* c) { return activation_forward(kind, g.input("x"), c); },
      [kind](const Tensor& dy, const ActivationCache& c) { return activation_backward(kind, dy, c); });
}

void check_softmax(const fs::path& dir) {
  check_unary<SoftmaxCache>(
      dir, "softmax", [](const Golden& g, SoftmaxCache* c) { return softmax_forward(g.input("x"), c); },
      softmax_backward);
}

void check_log_softmax(const fs::path& dir) {
  check_unary<SoftmaxCache>(
      dir, "log_softmax", [](const Golden& g, SoftmaxCache* c) { return log_softmax_forward(g.input("x"), c); },
      log_softmax_backward);
}

void check_layer_norm(const fs::path& dir) {
  const Golden golden = load_case(dir, "layer_norm");
  ParameterStore store;
  LayerNorm norm(store, "norm", {.features = golden.metadata_int("features")});
  golden.load_parameters(store, "norm");
  LayerNormCache cache;
  EXPECT_TRUE(compare("y", norm.forward(golden.input("x"), &cache), golden.output("y"), kOutputTolerance));
  EXPECT_TRUE(
      compare("dx", norm.backward(golden.grad_output("y"), cache, true), golden.grad_input("x"), kGradientTolerance));
  EXPECT_TRUE(compare_parameter_grads(store, "norm", golden));
}

void check_embedding(const fs::path& dir) {
  const Golden golden = load_case(dir, "embedding");
  ParameterStore store;
  Rng rng(0);
  Embedding embedding(
      store, "emb", {.num_embeddings = golden.metadata_int("num_embeddings"), .dim = golden.metadata_int("dim")}, rng);
  golden.load_parameters(store, "emb");
  EmbeddingCache cache;
  const Tensor y = embedding.forward(golden.input_indices("indices"), golden.input("indices").shape(), &cache);
  EXPECT_TRUE(compare("y", y, golden.output("y"), kOutputTolerance));
  embedding.backward(golden.grad_output("y"), cache);
  EXPECT_TRUE(compare_parameter_grads(store, "emb", golden));
}

void check_attention(const fs::path& dir, const std::string& name) {
  const Golden golden = load_case(dir, name);
  ParameterStore store;
  Rng rng(0);
  MultiheadAttention attention(
      store, "attn", {.embed_dim = golden.metadata_int("embed_dim"), .num_heads = golden.metadata_int("num_heads")},
      rng);
  golden.load_parameters(store, "attn");
  const bool self_attention = golden.metadata_int("self_attention") != 0;
  const Tensor& query = golden.input("query");
  MultiheadAttentionCache cache;
  const Tensor y = attention.forward(query, golden.input("key"), golden.input("value"),
                                     golden.input_mask("key_padding_mask"), {}, &cache);
  EXPECT_TRUE(y.all_finite()) << "a fully masked row must be defined";
  EXPECT_TRUE(compare("y", y, golden.output("y"), kOutputTolerance));
  MultiheadAttentionGrads grads = attention.backward(golden.grad_output("y"), cache, true);
  if (self_attention) {
    grads.query.vector() += grads.key.vector() + grads.value.vector();
  } else {
    EXPECT_TRUE(compare("dkey", grads.key, golden.grad_input("key"), kGradientTolerance));
    EXPECT_TRUE(compare("dvalue", grads.value, golden.grad_input("value"), kGradientTolerance));
  }
  EXPECT_TRUE(compare("dquery", grads.query, golden.grad_input("query"), kGradientTolerance));
  EXPECT_TRUE(compare_parameter_grads(store, "attn", golden));
}

void check_encoder_layer(const fs::path& dir) {
  const Golden golden = load_case(dir, "transformer_encoder_layer");
  ParameterStore store;
  Rng rng(0);
  TransformerEncoderLayer layer(store, "layer",
                                {.d_model = golden.metadata_int("d_model"),
                                 .num_heads = golden.metadata_int("num_heads"),
                                 .dim_feedforward = golden.metadata_int("dim_feedforward")},
                                rng);
  golden.load_parameters(store, "layer");
  TransformerEncoderLayerCache cache;
  const Tensor y = layer.forward(golden.input("x"), golden.input_mask("key_padding_mask"), {}, &cache);
  EXPECT_TRUE(compare("y", y, golden.output("y"), kOutputTolerance));
  EXPECT_TRUE(
      compare("dx", layer.backward(golden.grad_output("y"), cache, true), golden.grad_input("x"), kGradientTolerance));
  EXPECT_TRUE(compare_parameter_grads(store, "layer", golden));
}

void check_max_pool(const fs::path& dir) {
  check_unary<MaxPoolCache>(
      dir, "max_pool",
      [](const Golden& g, MaxPoolCache* c) { return max_pool_forward(g.input("x"), 1, g.input_mask("mask"), c); },
      max_pool_backward);
}

void check_mean_pool(const fs::path& dir) {
  check_unary<MeanPoolCache>(
      dir, "mean_pool",
      [](const Golden& g, MeanPoolCache* c) { return mean_pool_forward(g.input("x"), 1, g.input_mask("mask"), c); },
      mean_pool_backward);
}

void check_tensor_ops(const fs::path& dir) {
  const Golden golden = load_case(dir, "tensor_ops");
  const Tensor &a = golden.input("a"), &b = golden.input("b"), &x = golden.input("x");
  const std::vector<int64_t> indices = golden.input_indices("indices");
  EXPECT_TRUE(compare("concat", concat({&a, &b}, 1), golden.output("concat"), kOutputTolerance));
  EXPECT_TRUE(compare("slice", slice(x, 2, 1, 3), golden.output("slice"), kOutputTolerance));
  EXPECT_TRUE(compare("gather", gather(x, 1, indices), golden.output("gather"), kOutputTolerance));
  // The reference's three outputs share x, so its gradient is the sum of slice's and gather's.
  const std::vector<Tensor> d_parts = concat_backward(golden.grad_output("concat"), {a.dim(1), b.dim(1)}, 1);
  Tensor dx = slice_backward(golden.grad_output("slice"), x.shape(), 2, 1);
  dx.vector() += gather_backward(golden.grad_output("gather"), x.shape(), 1, indices).vector();
  EXPECT_TRUE(compare("da", d_parts[0], golden.grad_input("a"), kGradientTolerance));
  EXPECT_TRUE(compare("db", d_parts[1], golden.grad_input("b"), kGradientTolerance));
  EXPECT_TRUE(compare("dx", dx, golden.grad_input("x"), kGradientTolerance));
}

void check_gmm_loss(const fs::path& dir) {
  const Golden golden = load_case(dir, "gmm_loss");
  GmmLossCache cache;
  const GmmLossResult result =
      gmm_loss_forward(golden.input("gmm"), golden.input("scores"), golden.input("gt"), {}, &cache);
  EXPECT_TRUE(compare("loss", Tensor({1}, {result.loss}), golden.output("loss"), kOutputTolerance));
  EXPECT_TRUE(compare("gmm_nll", Tensor({1}, {result.gmm_nll}), golden.output("gmm_nll"), kOutputTolerance));
  EXPECT_TRUE(compare("score_ce", Tensor({1}, {result.score_ce}), golden.output("score_ce"), kOutputTolerance));
  const Tensor& expected_best = golden.output("best_mode");
  ASSERT_EQ(static_cast<int64_t>(result.best_mode.size()), expected_best.numel());
  for (int64_t i = 0; i < expected_best.numel(); ++i)
    EXPECT_EQ(result.best_mode[static_cast<size_t>(i)], static_cast<int64_t>(expected_best[i]))
        << "best mode of agent row " << i;
  EXPECT_TRUE(compare("best_mode_mu", result.best_mode_mu, golden.output("best_mode_mu"), kOutputTolerance));
  const GmmLossGrads grads = gmm_loss_backward(golden.grad_output("loss")[0], cache);
  EXPECT_TRUE(compare("dgmm", grads.gmm, golden.grad_input("gmm"), kGradientTolerance));
  EXPECT_TRUE(compare("dscores", grads.scores, golden.grad_input("scores"), kGradientTolerance));
}

std::vector<ParityCase> all_cases() {
  std::vector<ParityCase> cases = {
      {"linear", check_linear},
      {"softmax", check_softmax},
      {"log_softmax", check_log_softmax},
      {"layer_norm", check_layer_norm},
      {"embedding", check_embedding},
      {"attention_cross", [](const fs::path& d) { check_attention(d, "attention_cross"); }},
      {"attention_fully_masked", [](const fs::path& d) { check_attention(d, "attention_fully_masked"); }},
      {"transformer_encoder_layer", check_encoder_layer},
      {"max_pool", check_max_pool},
      {"mean_pool", check_mean_pool},
      {"tensor_ops", check_tensor_ops},
      {"gmm_loss", check_gmm_loss},
  };
  for (Activation kind :
       {Activation::kRelu, Activation::kGelu, Activation::kElu, Activation::kSigmoid, Activation::kTanh})
    cases.push_back(
        {"activation_" + std::string(activation_name(kind)), [kind](const fs::path& d) { check_activation(d, kind); }});
  return cases;
}

class LayersParity : public ::testing::TestWithParam<ParityCase> {};

TEST_P(LayersParity, CommittedGolden) { GetParam().check(testing::committed_golden_dir("layers")); }

INSTANTIATE_TEST_SUITE_P(Cases, LayersParity, ::testing::ValuesIn(all_cases()),
                         [](const auto& info) { return info.param.name; });

TEST(LayersParityLive, RerunsTheReferenceScript) { testing::run_live_parity("layers_reference.py", all_cases()); }

}  // namespace
}  // namespace up
