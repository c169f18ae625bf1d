#!/usr/bin/python3
"""numpy + scikit-learn reference for the trajectory dictionary (paper Algorithm 1, ref/uniplanner.md §6).

  dictionary_reference.py generate --pairs N --files F --seed S --out DIR
      writes DIR/pairs_000.npz ... : synthetic Waymo-style + Lyft-style pairs in the pair .npz format
      (history (n, 20, 5) float32, future (n, 80, 3) float32, source (n,) int32; 2 waymo, 3 lyft)
  dictionary_reference.py build PAIRS.npz ...
      runs Algorithm 1 with numpy features/binning and sklearn KMeans (k-means++, Lloyd, n_init=1,
      tol 1e-4, max_iter 300, one thread) per bin; prints pairs=, bins=, entries=, build_seconds=,
      compute_seconds= and compute_cpu_seconds= (without loading the pairs)

The generator follows core/world/unicycle_pairs.cpp in distribution (Table 1 shares per
source, unicycle with a speed ramp and an optional turn), not bit for bit: both implementations
read the same files, which is what the benchmark compares.
"""
import argparse
import os
import sys
import time

import numpy as np

DT = 0.1
RESOLUTION = np.array([2.0, 1.0, 0.02, 0.1, 0.1])
WAYMO = np.array([138125, 325731, 200120, 41365], dtype=np.float64)
LYFT = np.array([604197, 1585591, 219403, 84178], dtype=np.float64)


def generate_chunk(rng, n, waymo):
    shares = (WAYMO if waymo else LYFT) / (WAYMO if waymo else LYFT).sum()
    motion = rng.choice(4, size=n, p=shares)  # 0 stationary, 1 forward, 2 left, 3 right
    moving = motion != 0
    v0 = np.where(motion == 0, rng.uniform(0, 0.3, n), np.where(motion == 1, rng.uniform(1, 25, n), rng.uniform(2, 12, n)))
    accel = np.where(moving, 0.8 * rng.standard_normal(n), 0.0)
    turning = motion >= 2
    turn_rate = np.where(turning, np.where(motion == 2, 1.0, -1.0) * rng.uniform(0.12, 0.5, n), 0.0)
    turn_start = rng.uniform(0, 8, n)
    turn_ramp = rng.uniform(0.5, 3, n)
    t = np.arange(100) * DT
    speed = np.maximum(0.0, v0[:, None] + accel[:, None] * t[None, :])
    speed = np.maximum(0.0, speed + np.where(moving, 0.02, 0.0)[:, None] * rng.standard_normal((n, 100)))
    ramp = np.clip((t[None, :] - turn_start[:, None]) / turn_ramp[:, None], 0, 1)
    yaw_rate = turn_rate[:, None] * ramp * ramp * (3 - 2 * ramp) + 0.003 * rng.standard_normal((n, 100))
    heading = np.concatenate([np.zeros((n, 1)), np.cumsum(yaw_rate[:, :-1] * DT, axis=1)], axis=1)
    dx = np.concatenate([np.zeros((n, 1)), np.cumsum(speed[:, :-1] * np.cos(heading[:, :-1]) * DT, axis=1)], axis=1)
    dy = np.concatenate([np.zeros((n, 1)), np.cumsum(speed[:, :-1] * np.sin(heading[:, :-1]) * DT, axis=1)], axis=1)
    now = 19
    c, s = np.cos(heading[:, now])[:, None], np.sin(heading[:, now])[:, None]
    rx, ry = dx - dx[:, now:now + 1], dy - dy[:, now:now + 1]
    x, y, psi = c * rx + s * ry, -s * rx + c * ry, heading - heading[:, now:now + 1]
    history = np.stack([x[:, :20], y[:, :20], psi[:, :20], speed[:, :20], yaw_rate[:, :20]], axis=2).astype(np.float32)
    future = np.stack([x[:, 20:], y[:, 20:], psi[:, 20:]], axis=2).astype(np.float32)
    source = np.full(n, 2 if waymo else 3, dtype=np.int32)
    return history, future, source


def generate(args):
    os.makedirs(args.out, exist_ok=True)
    rng = np.random.default_rng(args.seed)
    n_waymo = int(round(args.pairs * WAYMO.sum() / (WAYMO.sum() + LYFT.sum())))
    bounds = np.linspace(0, args.pairs, args.files + 1).astype(np.int64)
    for f in range(args.files):
        begin, end = bounds[f], bounds[f + 1]
        parts = []
        if begin < n_waymo:
            parts.append(generate_chunk(rng, min(end, n_waymo) - begin, True))
        if end > n_waymo:
            parts.append(generate_chunk(rng, end - max(begin, n_waymo), False))
        history, future, source = (np.concatenate([p[i] for p in parts]) for i in range(3))
        np.savez(os.path.join(args.out, f"pairs_{f:03d}.npz"), history=history, future=future, source=source)


def motion_features(history):
    v, w = history[:, :, 3].astype(np.float64), history[:, :, 4].astype(np.float64)
    a = np.clip(np.diff(v, axis=1) / DT, -5.0, 5.0).mean(axis=1)
    kappa = np.clip(w / np.maximum(v, 0.1), -0.5, 0.5).mean(axis=1)
    alpha = (np.diff(w, axis=1) / DT).mean(axis=1)
    return np.stack([a, v.mean(axis=1), kappa, w.mean(axis=1), alpha], axis=1).astype(np.float32)


def build(args):
    from sklearn.cluster import KMeans
    from threadpoolctl import threadpool_limits

    load_start = time.perf_counter()
    histories, futures = [], []
    for path in args.pairs:
        with np.load(path) as z:
            histories.append(z["history"])
            futures.append(z["future"])
    history, future = np.concatenate(histories), np.concatenate(futures)
    del histories, futures
    n = len(history)
    start, cpu_start = time.perf_counter(), time.process_time()
    with threadpool_limits(1):
        keys = np.floor(motion_features(history).astype(np.float64) / RESOLUTION).astype(np.int64)
        order = np.lexsort(keys.T[::-1])  # stable: pair order within a bin
        sorted_keys = keys[order]
        cuts = np.flatnonzero(np.any(sorted_keys[1:] != sorted_keys[:-1], axis=1)) + 1
        bounds = np.concatenate([[0], cuts, [n]])
        kept = []
        for b in range(len(bounds) - 1):
            members = order[bounds[b]:bounds[b + 1]]
            if len(members) < 2:
                kept.extend(members.tolist())
                continue
            chosen = set()
            for data in (history[members].reshape(len(members), -1), future[members].reshape(len(members), -1)):
                model = KMeans(n_clusters=2, init="k-means++", n_init=1, max_iter=300, tol=1e-4,
                               algorithm="lloyd", random_state=args.seed).fit(data)
                for centre in model.cluster_centers_:
                    chosen.add(int(members[np.argmin(((data - centre) ** 2).sum(axis=1))]))
            kept.extend(sorted(chosen))
    seconds, cpu_seconds = time.perf_counter() - start, time.process_time() - cpu_start
    print("settings: KMeans(n_clusters=2, init='k-means++' (2 + ln k local trials), n_init=1, algorithm='lloyd', "
          "max_iter=300, tol=1e-4), one thread, histories and futures per bin of >= 2 pairs")
    print(f"pairs={n} bins={len(bounds) - 1} entries={len(kept)}")
    print(f"build_seconds={seconds + start - load_start:.3f} (load {start - load_start:.3f})")
    print(f"compute_seconds={seconds:.3f} (build_seconds without loading the pairs)")
    print(f"compute_cpu_seconds={cpu_seconds:.3f} (CPU time of compute_seconds)")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    g = sub.add_parser("generate")
    g.add_argument("--pairs", type=int, required=True)
    g.add_argument("--files", type=int, default=1)
    g.add_argument("--seed", type=int, default=1)
    g.add_argument("--out", required=True)
    b = sub.add_parser("build")
    b.add_argument("pairs", nargs="+")
    b.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    generate(args) if args.command == "generate" else build(args)


if __name__ == "__main__":
    sys.exit(main())
