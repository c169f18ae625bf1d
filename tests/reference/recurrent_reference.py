#!/usr/bin/env python3
"""PyTorch goldens for engine-recurrent's layers, losses and optimiser (tests/parity/recurrent_parity_test).

Every golden comes from torch.nn's / torch.optim's own modules, seeded, in float32, one file per
case, named as tests/common/golden.h describes (param., input., output., grad_output.,
grad_input., grad_param.; the configuration in __metadata__):
  lstm       nn.LSTM(3, 4, num_layers=2, batch_first=True); loss sum(y * grad_output.y)
  gru        nn.GRU(3, 4, num_layers=2, batch_first=True); the same
  smooth_l1  nn.SmoothL1Loss() (beta 1, mean)
  adamw      five torch.optim.AdamW steps under MultiStepLR([2, 4], 0.5): step.<k>.grad_param.<n>
             fed in, step.<k>.param.<n> after the step, output.lr the rate of each step
  clip       nn.utils.clip_grad_norm_(max_norm=1): input.grad.<n> -> output.grad.<n>, output.total_norm
  gftm       GFTM (d = 8) + pre-training head + L_Plan, forward and backward

  /usr/bin/python3 tests/reference/recurrent_reference.py [--out DIR]   (default: tests/reference/golden/recurrent)
"""
import argparse
import os
import sys

import numpy as np
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import safetensors_io  # noqa: E402


def params_of(module, tag="param"):
    return {f"{tag}.{name}": p.detach().numpy().copy() for name, p in module.named_parameters()}


def grads_of(module, tag="grad_param"):
    return {f"{tag}.{name}": p.grad.detach().numpy().copy() for name, p in module.named_parameters()}


def recurrent_golden(module, x_shape):
    x = torch.randn(*x_shape, requires_grad=True)
    y, _ = module(x)
    dy = torch.randn_like(y)
    (y * dy).sum().backward()
    out = params_of(module) | grads_of(module)
    out |= {"input.x": x.detach().numpy(), "output.y": y.detach().numpy(), "grad_output.y": dy.numpy(),
            "grad_input.x": x.grad.numpy()}
    metadata = {"input_size": module.input_size, "hidden_size": module.hidden_size, "num_layers": module.num_layers}
    return out, metadata


def smooth_l1_golden():
    prediction = (torch.randn(4, 7) * 2).requires_grad_()
    target = torch.randn(4, 7)
    loss = torch.nn.SmoothL1Loss()(prediction, target)
    loss.backward()
    return {"input.prediction": prediction.detach().numpy(), "input.target": target.numpy(),
            "output.loss": loss.detach().reshape(1).numpy(), "grad_input.prediction": prediction.grad.numpy()}, {}


def adamw_golden():
    fc = torch.nn.Linear(4, 3)
    out = params_of(fc)
    optimiser = torch.optim.AdamW(fc.parameters(), lr=0.01, betas=(0.9, 0.999), eps=1e-8, weight_decay=0.1)
    schedule = torch.optim.lr_scheduler.MultiStepLR(optimiser, milestones=[2, 4], gamma=0.5)
    lrs = []
    for step in range(1, 6):
        lrs.append(optimiser.param_groups[0]["lr"])
        for name, p in fc.named_parameters():
            # Gradients of very different scales per step, so bias correction and eps both matter.
            p.grad = torch.randn_like(p) * (10.0 ** (step - 3))
            out[f"step.{step}.grad_param.{name}"] = p.grad.numpy().copy()
        optimiser.step()
        schedule.step()
        for name, p in fc.named_parameters():
            out[f"step.{step}.param.{name}"] = p.detach().numpy().copy()
    out["output.lr"] = np.array(lrs, dtype=np.float32)
    return out, {"lr": 0.01, "beta1": 0.9, "beta2": 0.999, "eps": 1e-8, "weight_decay": 0.1,
                 "milestones": "2,4", "gamma": 0.5}


def clip_golden():
    fc = torch.nn.Linear(5, 3)
    for p in fc.parameters():
        p.grad = torch.randn_like(p)
    out = grads_of(fc, "input.grad")
    total = torch.nn.utils.clip_grad_norm_(fc.parameters(), max_norm=1.0)
    out |= grads_of(fc, "output.grad")
    out["output.total_norm"] = total.reshape(1).numpy()
    return out, {"max_norm": 1.0}


class Gftm(torch.nn.Module):
    """ref/uniplanner.md §3: LSTM + GRU over the history, max over time, concat, Linear + ReLU."""

    def __init__(self, d):
        super().__init__()
        self.lstm = torch.nn.LSTM(5, d, batch_first=True)
        self.gru = torch.nn.GRU(5, d, batch_first=True)
        self.fusion = torch.nn.Linear(2 * d, d)

    def forward(self, history):
        lstm = self.lstm(history)[0].max(dim=1).values
        gru = self.gru(history)[0].max(dim=1).values
        return torch.relu(self.fusion(torch.cat([lstm, gru], dim=-1)))


class GftmPretraining(torch.nn.Module):
    def __init__(self, d):
        super().__init__()
        self.gftm = Gftm(d)
        self.gftm_head = torch.nn.Sequential(torch.nn.Linear(d, 2 * d), torch.nn.ReLU(), torch.nn.Linear(2 * d, 240))

    def forward(self, history):
        prior = self.gftm(history)
        return prior, self.gftm_head(prior).reshape(-1, 80, 3)


def plan_loss(predicted, target):
    huber = torch.nn.SmoothL1Loss()
    return huber(predicted[..., :2], target[..., :2]) + huber(predicted[..., 2], target[..., 2])


def gftm_golden():
    model = GftmPretraining(8)
    history = torch.randn(4, 20, 5)
    future = torch.randn(4, 80, 3) * 0.5
    prior, predicted = model(history)
    loss = plan_loss(predicted, future)
    loss.backward()
    out = params_of(model) | grads_of(model)
    out |= {"input.history": history.numpy(), "input.future": future.numpy(), "output.prior": prior.detach().numpy(),
            "output.predicted": predicted.detach().numpy(), "output.loss": loss.detach().reshape(1).numpy()}
    return out, {"hidden": 8}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "golden", "recurrent"))
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    torch.set_num_threads(1)
    goldens = {
        "lstm": lambda: recurrent_golden(torch.nn.LSTM(3, 4, num_layers=2, batch_first=True), (2, 5, 3)),
        "gru": lambda: recurrent_golden(torch.nn.GRU(3, 4, num_layers=2, batch_first=True), (2, 5, 3)),
        "smooth_l1": smooth_l1_golden,
        "adamw": adamw_golden,
        "clip": clip_golden,
        "gftm": gftm_golden,
    }
    for seed, (name, make) in enumerate(goldens.items()):
        torch.manual_seed(1000 + seed)
        tensors, metadata = make()
        metadata |= {"case": name, "torch": torch.__version__}
        safetensors_io.save(os.path.join(args.out, f"{name}.safetensors"), tensors, metadata)
    print(f"wrote {len(goldens)} goldens to {args.out}")


if __name__ == "__main__":
    main()
