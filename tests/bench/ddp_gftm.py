#!/usr/bin/env python3
"""The GFTM pre-training step data-parallel in PyTorch DDP (gloo, CPU): the side of scaling_vs_ddp.sh
that users compare us with.

The model, loss and optimiser are tests/reference/recurrent_reference.py's (the PyTorch goldens the
native GFTM is checked against): GFTM + pre-training head, L_Plan, AdamW(lr 2e-3). Every process
trains on its own `--batch` random samples with one thread; with `--world 2` the processes are
spawned on this machine, wrap the model in DistributedDataParallel (its default buckets: 1 MiB
first, then 25 MiB) and all-reduce over gloo. Prints, from rank 0:
  world_size=, seconds_per_step= (the slowest rank's mean), samples_per_s= (global) last.

  /usr/bin/python3 tests/bench/ddp_gftm.py --world 2 --batch 500 --hidden 256 --steps 4 --warmup 2
"""
import argparse
import os
import sys
import time

import torch
import torch.distributed as dist
import torch.multiprocessing as mp

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "reference"))
from recurrent_reference import GftmPretraining, plan_loss  # noqa: E402


def train(rank, args):
    torch.set_num_threads(1)
    torch.manual_seed(42)  # the same initial parameters on every rank, as DDP requires
    model = GftmPretraining(args.hidden)
    if args.world > 1:
        dist.init_process_group("gloo", init_method=f"tcp://127.0.0.1:{args.port}", rank=rank,
                                world_size=args.world)
        model = torch.nn.parallel.DistributedDataParallel(model)
    optimiser = torch.optim.AdamW(model.parameters(), lr=2e-3)
    generator = torch.Generator().manual_seed(43 + rank)  # every rank its own samples
    history = torch.randn(args.batch, 20, 5, generator=generator)
    future = torch.randn(args.batch, 80, 3, generator=generator) * 2

    def step():
        optimiser.zero_grad()
        loss = plan_loss(model(history)[1], future)
        loss.backward()  # DDP all-reduces its buckets during backward
        optimiser.step()

    for _ in range(args.warmup):
        step()
    if args.world > 1:
        dist.barrier()
    start = time.perf_counter()
    for _ in range(args.steps):
        step()
    seconds = torch.tensor([(time.perf_counter() - start) / args.steps])
    if args.world > 1:
        dist.all_reduce(seconds, op=dist.ReduceOp.MAX)
        dist.destroy_process_group()
    if rank == 0:
        print(f"world_size={args.world}")
        print(f"seconds_per_step={seconds.item():.6f}")
        print(f"samples_per_s={args.world * args.batch / seconds.item():.1f}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--world", type=int, default=2)
    parser.add_argument("--batch", type=int, default=500, help="samples per rank and step")
    parser.add_argument("--hidden", type=int, default=256)
    parser.add_argument("--steps", type=int, default=4)
    parser.add_argument("--warmup", type=int, default=2)
    parser.add_argument("--port", type=int, default=29517)
    args = parser.parse_args()
    if args.world < 1 or args.batch < 1 or args.steps < 1:
        parser.error("--world, --batch and --steps must be positive")
    if args.world == 1:
        train(0, args)
    else:
        mp.spawn(train, args=(args,), nprocs=args.world)


if __name__ == "__main__":
    main()
