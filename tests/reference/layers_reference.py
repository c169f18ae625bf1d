#!/usr/bin/python3
"""PyTorch reference for the native layers and losses (tests/parity/core/nn/layers_test.cpp).

Run with Debian's interpreter (python3-torch):  /usr/bin/python3 layers_reference.py --out DIR
It writes one safetensors file per case into DIR; the committed copies live in
tests/reference/golden/layers/. Every case uses torch.nn's own modules (or torch.nn.functional,
for the parameter-free ops) with fixed seeds.

File layout (the generic golden format of tests/common/golden.h):
  param.<state_dict name>        weights, as the module's state_dict names them
  input.<name>                   inputs (float32 values; masks as 1.0 = ignore, indices as floats)
  output.<name>                  forward outputs
  grad_output.<name>             the upstream gradient fed to backward
  grad_input.<name>              gradients of the inputs
  grad_param.<state_dict name>   gradients of the weights
  __metadata__                   the layer configuration (integers and floats as strings)

Inputs are drawn in float32 and the computation runs in float64 (module.double()), so the golden
is the exact answer for the float32 inputs and the C++ float32 error is what the test measures.
NaN in an output or gradient means "PyTorch leaves this undefined" (a fully masked attention
row); the comparison skips those elements.
"""
import argparse
import math
import os
import sys

import torch
import torch.nn.functional as F

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import safetensors_io  # noqa: E402


def uniform(shape, generator, low=-1.0, high=1.0):
    return (torch.rand(shape, generator=generator, dtype=torch.float32) * (high - low) + low)


def as_input(tensor):
    """float32 values, computed in float64, with gradient tracking."""
    return tensor.double().requires_grad_(True)


class Case:
    """Collects the tensors of one golden file."""

    def __init__(self, name, seed):
        self.name = name
        self.generator = torch.Generator().manual_seed(seed)
        torch.manual_seed(seed)
        self.tensors = {}
        self.metadata = {"case": name, "torch": torch.__version__}

    def put(self, kind, name, tensor):
        self.tensors[f"{kind}.{name}"] = tensor.detach().double().numpy()

    def randomise_parameters(self, module, low=-0.5, high=0.5):
        """Biases and norm weights default to 0/1, which would hide their terms: draw them."""
        with torch.no_grad():
            for name, parameter in module.named_parameters():
                if parameter.dim() == 1:
                    parameter.copy_(uniform(parameter.shape, self.generator, low, high))
                    if "norm" in name and name.endswith("weight"):
                        parameter.add_(1.0)

    def put_parameters(self, module):
        for name, parameter in module.state_dict().items():
            self.put("param", name, parameter)

    def put_parameter_grads(self, module):
        for name, parameter in module.named_parameters():
            self.put("grad_param", name, parameter.grad)

    def backward(self, outputs):
        """outputs: dict name -> tensor; draws grad_output per output and runs one backward."""
        total = 0.0
        for name, output in outputs.items():
            grad = uniform(output.shape, self.generator).double()
            self.put("output", name, output)
            self.put("grad_output", name, grad)
            total = total + (output * grad).sum()
        total.backward()

    def save(self, directory):
        safetensors_io.save(os.path.join(directory, self.name + ".safetensors"), self.tensors,
                            self.metadata)


# ------------------------------------------------------------------------------------------------
# Cases
# ------------------------------------------------------------------------------------------------

def module_case(name, seed, make_module, shape, low=-1.0, high=1.0, randomise=False,
                **metadata):
    """One torch.nn module on one input x: weights, y, dx and every weight gradient."""
    case = Case(name, seed)
    module = make_module()
    case.metadata.update(metadata)
    if randomise:
        case.randomise_parameters(module)
    x = as_input(uniform(shape, case.generator, low, high))
    case.put_parameters(module)
    module.double()
    case.put("input", "x", x)
    case.backward({"y": module(x)})
    case.put("grad_input", "x", x.grad)
    case.put_parameter_grads(module)
    return case


ACTIVATIONS = {
    "relu": torch.nn.ReLU(),
    "gelu": torch.nn.GELU(),  # exact erf form (approximate="none")
    "elu": torch.nn.ELU(),
    "sigmoid": torch.nn.Sigmoid(),
    "tanh": torch.nn.Tanh(),
}


def unary_case(name, module, shape, seed):
    """A parameter-free x -> y case (activations, softmax, log-softmax)."""
    case = Case(name, seed)
    x = as_input(uniform(shape, case.generator, -3.0, 3.0))
    case.put("input", "x", x)
    case.backward({"y": module(x)})
    case.put("grad_input", "x", x.grad)
    return case


def embedding_case():
    case = Case("embedding", 5)
    module = torch.nn.Embedding(5, 3)
    case.metadata.update(num_embeddings=5, dim=3)
    indices = torch.tensor([[0, 3, 3], [1, 4, 3]])
    case.put_parameters(module)
    module.double()
    case.put("input", "indices", indices)
    case.backward({"y": module(indices)})
    case.put_parameter_grads(module)
    return case


def attention_case(name, batch, queries, keys, self_attention, ignored):
    """ignored: list of (b, s) keys to mask. Fully masked batch elements are left out of torch's
    computation (torch gives NaN there) and written as NaN, with zero grad_output."""
    case = Case(name, 6)
    d, heads = 8, 2
    module = torch.nn.MultiheadAttention(d, heads, batch_first=True)
    case.metadata.update(embed_dim=d, num_heads=heads, self_attention=int(self_attention))
    case.randomise_parameters(module)
    case.put_parameters(module)
    module.double()
    query = as_input(uniform((batch, queries, d), case.generator))
    key = query if self_attention else as_input(uniform((batch, keys, d), case.generator))
    value = query if self_attention else as_input(uniform((batch, keys, d), case.generator))
    mask = torch.zeros(batch, keys, dtype=torch.bool)
    for b, s in ignored:
        mask[b, s] = True
    defined = (~mask).any(dim=1)  # batch elements torch defines
    y_defined, _ = module(query[defined], key[defined], value[defined],
                          key_padding_mask=mask[defined], need_weights=False)
    y = torch.full((batch, queries, d), math.nan, dtype=torch.float64)
    y[defined] = y_defined.detach()
    grad = uniform(y.shape, case.generator).double()
    grad[~defined] = 0.0
    (y_defined * grad[defined]).sum().backward()
    case.put("input", "query", query)
    case.put("input", "key", key)
    case.put("input", "value", value)
    case.put("input", "key_padding_mask", mask)
    case.put("output", "y", y)
    case.put("grad_output", "y", grad)
    for tensor_name, tensor in (("query", query), ("key", key), ("value", value)):
        if self_attention and tensor_name != "query":
            continue
        g = tensor.grad.clone()
        g[~defined] = math.nan
        case.put("grad_input", tensor_name, g)
    case.put_parameter_grads(module)
    return case


def encoder_layer_case():
    case = Case("transformer_encoder_layer", 7)
    d, heads, ff = 8, 2, 16
    module = torch.nn.TransformerEncoderLayer(d, heads, ff, dropout=0.0, activation="gelu",
                                              batch_first=True, norm_first=False)
    case.metadata.update(d_model=d, num_heads=heads, dim_feedforward=ff)
    case.randomise_parameters(module)
    case.put_parameters(module)
    module.double()
    x = as_input(uniform((2, 5, d), case.generator))
    mask = torch.zeros(2, 5, dtype=torch.bool)
    mask[0, 4] = True
    mask[1, 1] = True
    mask[1, 2] = True
    case.put("input", "x", x)
    case.put("input", "key_padding_mask", mask)
    case.backward({"y": module(x, src_key_padding_mask=mask)})
    case.put("grad_input", "x", x.grad)
    case.put_parameter_grads(module)
    return case


def pooling_case(name):
    """Masked max / mean over axis 1 of (2, 5, 3); batch 1 keeps only positions 0 and 4."""
    case = Case(name, 8)
    x = as_input(uniform((2, 5, 3), case.generator))
    mask = torch.zeros(2, 5, dtype=torch.bool)
    mask[0, 2] = True
    mask[1, 1:4] = True
    if name == "max_pool":
        y = x.masked_fill(mask[:, :, None], -math.inf).max(dim=1).values
    else:
        valid = (~mask).double()[:, :, None]
        y = (x * valid).sum(dim=1) / valid.sum(dim=1)
    case.put("input", "x", x)
    case.put("input", "mask", mask)
    case.backward({"y": y})
    case.put("grad_input", "x", x.grad)
    return case


def tensor_ops_case():
    """concat (axis 1), narrow (axis 2), gather (axis 1) in one file."""
    case = Case("tensor_ops", 9)
    a = as_input(uniform((2, 3, 4), case.generator))
    b = as_input(uniform((2, 2, 4), case.generator))
    x = as_input(uniform((2, 4, 3), case.generator))
    indices = torch.tensor([[3, 0, 3], [1, 1, 2]])
    concat = torch.cat([a, b], dim=1)
    sliced = x.narrow(2, 1, 2)
    gathered = torch.gather(x, 1, indices[:, :, None].expand(2, 3, 3))
    for name, tensor in (("a", a), ("b", b), ("x", x), ("indices", indices)):
        case.put("input", name, tensor)
    case.backward({"concat": concat, "slice": sliced, "gather": gathered})
    for name, tensor in (("a", a), ("b", b), ("x", x)):
        case.put("grad_input", name, tensor.grad)
    return case


def imitation_loss(gmm, scores, ground_truth):
    """GameFormer/train_utils.py imitation_loss (ref/gameformer.md §3.1)."""
    batch, agents = gmm.shape[0], gmm.shape[1]
    distance = torch.norm(gmm[..., :2] - ground_truth[:, :, None, :, :2], dim=-1)
    best_mode = torch.argmin(distance.mean(-1), dim=-1)
    b_index = torch.arange(batch)[:, None]
    n_index = torch.arange(agents)[None, :]
    best = gmm[b_index, n_index, best_mode]  # (B, N, T, 4)
    dx = ground_truth[..., 0] - best[..., 0]
    dy = ground_truth[..., 1] - best[..., 1]
    log_std_x = torch.clamp(best[..., 2], -2, 2)
    log_std_y = torch.clamp(best[..., 3], -2, 2)
    gmm_loss = log_std_x + log_std_y + 0.5 * (torch.square(dx / torch.exp(log_std_x)) +
                                              torch.square(dy / torch.exp(log_std_y)))
    gmm_loss = torch.mean(gmm_loss)
    score_loss = F.cross_entropy(scores.permute(0, 2, 1), best_mode, label_smoothing=0.2,
                                 reduction="none")
    score_loss = torch.mean(score_loss * torch.ne(ground_truth[:, :, 0, 0], 0))
    return gmm_loss, score_loss, best_mode, best[..., :2]


def gmm_loss_case():
    case = Case("gmm_loss", 10)
    batch, agents, modes, steps = 2, 3, 4, 5
    gmm = as_input(uniform((batch, agents, modes, steps, 4), case.generator, -3.0, 3.0))
    scores = as_input(uniform((batch, agents, modes), case.generator, -2.0, 2.0))
    gt = uniform((batch, agents, steps, 3), case.generator, -3.0, 3.0).double()
    gt[1, 2, 0, 0] = 0.0  # this agent's score loss is masked
    gmm_nll, score_ce, best_mode, best_mu = imitation_loss(gmm, scores, gt)
    loss = (gmm_nll + score_ce).reshape(1)
    for name, tensor in (("gmm", gmm), ("scores", scores), ("gt", gt)):
        case.put("input", name, tensor)
    case.put("output", "gmm_nll", gmm_nll.reshape(1))
    case.put("output", "score_ce", score_ce.reshape(1))
    case.put("output", "best_mode", best_mode)
    case.put("output", "best_mode_mu", best_mu)
    case.put("output", "loss", loss)
    case.put("grad_output", "loss", torch.ones(1))
    loss.sum().backward()
    case.put("grad_input", "gmm", gmm.grad)
    case.put("grad_input", "scores", scores.grad)
    return case


def all_cases():
    yield module_case("linear", 1, lambda: torch.nn.Linear(5, 3), (2, 4, 5),
                      in_features=5, out_features=3)
    for name, module in ACTIVATIONS.items():
        yield unary_case("activation_" + name, module, (3, 7), seed=2)
    yield unary_case("softmax", torch.nn.Softmax(dim=-1), (2, 3, 5), seed=3)
    yield unary_case("log_softmax", torch.nn.LogSoftmax(dim=-1), (2, 3, 5), seed=3)
    yield module_case("layer_norm", 4, lambda: torch.nn.LayerNorm(6), (2, 3, 6), -2.0, 2.0,
                      randomise=True, features=6)
    yield embedding_case()
    yield attention_case("attention_cross", batch=2, queries=3, keys=5, self_attention=False,
                         ignored=[(0, 1), (1, 3), (1, 4)])
    yield attention_case("attention_fully_masked", batch=3, queries=4, keys=4,
                         self_attention=True,
                         ignored=[(1, 0), (1, 1), (1, 2), (1, 3), (2, 3)])
    yield encoder_layer_case()
    yield pooling_case("max_pool")
    yield pooling_case("mean_pool")
    yield tensor_ops_case()
    yield gmm_loss_case()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, help="directory for the .safetensors goldens")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    torch.set_num_threads(1)
    count = 0
    for case in all_cases():
        case.save(args.out)
        count += 1
    print(f"wrote {count} golden files to {args.out}")


if __name__ == "__main__":
    main()
