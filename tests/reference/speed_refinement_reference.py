#!/usr/bin/python3
"""Independent references for GameFormer-Planner's speed refinement (core/simulation/planning_stack/
speed_refinement.h; tests/parity/core/simulation/planning_stack/speed_refinement_parity_test.cpp).

Run with Debian's interpreter (python3-numpy, python3-scipy):
    /usr/bin/python3 speed_refinement_reference.py --out DIR
It writes one safetensors file per case into DIR; the committed copies live in
tests/reference/golden/speed_refinement/.

The residuals are written here again from ref/gameformer_planner_loop.md §4 in numpy (the seven terms,
their weights and time indices, the masks held constant in the Jacobian), and two solvers run on
them, both in float64 on float32-rounded inputs:
  * the same Gauss-Newton loop as GF's Theseus 0.1.3 run (step 0.3, 20 iterations, relative
    tolerance 1e-3, absolute 1e-10, best iterate kept, the start counting as a best), step by step:
    its cost after every step, the iteration it stopped at, the best iteration and the result;
    and the same loop run to convergence (200 iterations, relative tolerance 0);
  * scipy.optimize.least_squares (trust region reflective, the same residuals and Jacobian, tight
    tolerances) from the same start: the optimum of the same cost, reached by another method.
Fixed-step Gauss-Newton does not reach the optimum in GF's 20 steps (the cost roughly halves per
step), and near a discontinuity of the cost (the acceleration bounds and the end term's dead band
switch on and off) it never settles; where the long run settles, it must be scipy's optimum.

File layout (tests/common/golden.h):
  input.speed0 (1,), input.accel0 (1,), input.network_arc_lengths (80,), input.target_speeds (80,),
  input.occupancy (30, 120), input.initial_speeds (80,)      (the raw ds_init; the solver clamps it)
  output.gf_costs (iterations + 1,), output.gf_speeds (80,), output.gf_arc_lengths (80,)
  output.long_costs (...), output.long_speeds (80,)
  output.optimum_speeds (80,)                                (scipy's optimum, before clamping)
  __metadata__: family, gf_iterations, gf_best_iteration, gf_converged (0/1), long_iterations,
                long_best_iteration, long_converged, optimum_cost, scipy
"""
import argparse
import os
import sys

import numpy as np
import scipy
from scipy.optimize import least_squares

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import safetensors_io  # noqa: E402

N = 80
DT = 0.1
FRONT_LENGTH = 4.049
CELLS = 120
ROWS = 30
SAFETY_STEPS = [1, 3, 6, 9, 14, 19, 24, 29]
WEIGHTS = {"speed_nonnegative": 100.0, "acceleration": 0.1, "speed_target": 0.3,
           "acceleration_bounds": 10.0, "jerk": 1.0, "safety": 100.0, "end": 3.0}
GF_SETTINGS = {"step": 0.3, "iterations": 20, "rel": 1e-3, "abs": 1e-10}
LONG_SETTINGS = {"step": 0.3, "iterations": 200, "rel": 0.0, "abs": 1e-10}


def linearize(x, p):
    """Weighted residual (409,) and Jacobian (409, 80) at speeds x."""
    difference = (np.eye(N) - np.eye(N, k=-1)) / DT          # a = D x - (v0 / DT) e_0
    a = np.diff(np.concatenate([[p["speed0"]], x])) / DT
    j = np.diff(np.concatenate([[p["accel0"]], a])) / DT
    s = np.cumsum(x * DT)
    blocks = []
    negative = (x < 0).astype(float)
    blocks.append(("speed_nonnegative", x * negative, np.diag(negative)))
    blocks.append(("acceleration", a, difference))
    blocks.append(("speed_target", x - p["target_speeds"], np.eye(N)))
    outside = ((a < -4.0) | (a > 2.4)).astype(float)
    blocks.append(("acceleration_bounds", a * outside, difference * outside[:, None]))
    blocks.append(("jerk", j, difference @ difference))
    cells = np.arange(CELLS)
    rows, slopes = [], []
    for t in SAFETY_STEPS:
        front = s[t] + FRONT_LENGTH
        active = p["occupancy"][t] * (front > cells)
        rows.append(np.sum((front - cells) * active))
        slope = np.zeros(N)
        slope[: t + 1] = DT * active.sum()
        slopes.append(slope)
    blocks.append(("safety", np.array(rows), np.array(slopes)))
    e = s[-1] - p["network_arc_lengths"][-1]
    on = float(abs(e) > 3.0)
    blocks.append(("end", np.array([e * on]), np.full((1, N), DT * on)))
    r = np.concatenate([WEIGHTS[name] * value for name, value, _ in blocks])
    jac = np.vstack([WEIGHTS[name] * jacobian for name, _, jacobian in blocks])
    return r, jac


def cost(x, p):
    r, _ = linearize(x, p)
    return 0.5 * float(r @ r)


def gauss_newton(x0, p, settings):
    """Theseus' loop (nonlinear_optimizer.py _optimize_loop, track_best_solution=True)."""
    x = np.maximum(x0, 0.0)
    best, best_cost, best_iteration = x.copy(), cost(x, p), 0
    previous, costs, iterations, converged = best_cost, [best_cost], 0, False
    for it in range(1, settings["iterations"] + 1):
        r, jac = linearize(x, p)
        lower = np.linalg.cholesky(jac.T @ jac)
        delta = np.linalg.solve(lower.T, np.linalg.solve(lower, -(jac.T @ r)))
        x = x + settings["step"] * delta
        current = cost(x, p)
        iterations = it
        costs.append(current)
        if current < best_cost:
            best, best_cost, best_iteration = x.copy(), current, it
        change = abs(previous - current)
        if current < settings["abs"] or change < settings["abs"] or (previous > 0 and change / previous < settings["rel"]):
            converged = True
            break
        previous = current
    return {"speeds": np.maximum(best, 0.0), "costs": np.array(costs), "iterations": iterations,
            "best_iteration": best_iteration, "converged": converged}


def f32(values):
    return np.asarray(values, dtype=np.float32).astype(np.float64)


def box_occupancy(rng, s_net, boxes):
    """Ô (30, 120) of `boxes` neighbours moving along the path, masked to cells beyond s_net(t)."""
    occupancy = np.zeros((ROWS, CELLS))
    for _ in range(boxes):
        start, speed, length = rng.uniform(5, 50), rng.uniform(0, 10), rng.uniform(4, 5)
        for t in range(ROWS):
            centre = start + speed * (t + 1) * DT
            first = int(np.clip(centre - (length / 2 + 3), 0, CELLS) * 10)
            last = int(np.clip(centre + length / 2, 0, CELLS) * 10)
            sub = np.zeros(CELLS * 10)
            sub[first:last] = 1
            occupancy[t] = np.maximum(occupancy[t], sub.reshape(CELLS, 10).max(axis=1))
    return occupancy * (np.arange(CELLS)[None, :] > s_net[:ROWS, None])


def planning_case(rng):
    """A network plan snapped to the path: s_net on the 0.1 m grid, so ds_init moves in 1 m/s steps."""
    speed0, accel0 = rng.uniform(0, 15), rng.uniform(-2, 2)
    accel = np.cumsum(rng.normal(0, 0.3, N)).clip(-3, 2)
    speed = np.maximum(0, speed0 + np.cumsum(accel * DT))
    index = np.clip(np.round(np.cumsum(speed * DT) / 0.1 + rng.normal(0, 1, N)).astype(int), 0, 1199)
    s_net = 0.1 * index
    speed_limit = np.full(1200, rng.uniform(3, 15))
    if rng.random() < 0.5:
        speed_limit[rng.integers(100, 1200):] = 3.0  # a turn
    return {"speed0": speed0, "accel0": accel0, "network_arc_lengths": s_net,
            "target_speeds": speed_limit[index], "occupancy": box_occupancy(rng, s_net, rng.integers(0, 3)),
            "initial_speeds": np.diff(np.concatenate([[0.0], s_net])) / DT}


def steady_case(rng):
    """Cruising near the target with a smooth plan: no occupancy."""
    speed0 = rng.uniform(2, 14)
    wobble = np.convolve(rng.normal(0, rng.uniform(0.05, 1.0), N + 10), np.ones(11) / 11, "valid")[:N]
    initial = speed0 + wobble
    return {"speed0": speed0, "accel0": rng.normal(0, 0.3), "network_arc_lengths": np.cumsum(initial * DT) + rng.normal(0, 0.5),
            "target_speeds": np.full(N, speed0 + rng.normal(0, 0.5)), "occupancy": np.zeros((ROWS, CELLS)),
            "initial_speeds": initial}


def braking_case(rng):
    """A plan that drives on into a stopped vehicle: the safety rows are active."""
    speed0 = rng.uniform(5, 12)
    initial = np.full(N, speed0) + rng.normal(0, 0.2, N)
    s_net = np.cumsum(initial * DT)
    occupancy = np.zeros((ROWS, CELLS))
    stop = int(rng.uniform(15, 30))
    occupancy[:, stop:stop + 5] = 1
    occupancy *= np.arange(CELLS)[None, :] > s_net[:ROWS, None]
    return {"speed0": speed0, "accel0": rng.normal(0, 0.5), "network_arc_lengths": s_net,
            "target_speeds": np.full(N, rng.uniform(8, 13)), "occupancy": occupancy, "initial_speeds": initial}


FAMILIES = [("planning", planning_case, 12), ("steady", steady_case, 4), ("braking", braking_case, 4)]


def all_cases():
    rng = np.random.default_rng(2026)
    number = 0
    for family, make, count in FAMILIES:
        for _ in range(count):
            problem = {key: f32(value) for key, value in make(rng).items()}
            problem["speed0"], problem["accel0"] = float(problem["speed0"]), float(problem["accel0"])
            yield f"case_{number:02d}", family, problem
            number += 1


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, help="directory for the .safetensors goldens")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    for name, family, p in all_cases():
        gf = gauss_newton(p["initial_speeds"], p, GF_SETTINGS)
        long = gauss_newton(p["initial_speeds"], p, LONG_SETTINGS)
        optimum = least_squares(lambda x: linearize(x, p)[0], np.maximum(p["initial_speeds"], 0.0),
                                jac=lambda x: linearize(x, p)[1], method="trf",
                                xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=20000)
        tensors = {
            "input.speed0": [p["speed0"]], "input.accel0": [p["accel0"]],
            "input.network_arc_lengths": p["network_arc_lengths"], "input.target_speeds": p["target_speeds"],
            "input.occupancy": p["occupancy"], "input.initial_speeds": p["initial_speeds"],
            "output.gf_costs": gf["costs"], "output.gf_speeds": gf["speeds"],
            "output.gf_arc_lengths": np.cumsum(gf["speeds"] * DT),
            "output.long_costs": long["costs"], "output.long_speeds": long["speeds"],
            "output.optimum_speeds": optimum.x,
        }
        metadata = {"case": name, "family": family, "scipy": scipy.__version__,
                    "gf_iterations": gf["iterations"], "gf_best_iteration": gf["best_iteration"],
                    "gf_converged": int(gf["converged"]), "long_iterations": long["iterations"],
                    "long_best_iteration": long["best_iteration"], "long_converged": int(long["converged"]),
                    "optimum_cost": repr(float(optimum.cost))}
        safetensors_io.save(os.path.join(args.out, f"{name}.safetensors"), tensors, metadata)
        print(f"{name} {family:8s} gf: {gf['iterations']:2d} steps, best {gf['best_iteration']:2d}, "
              f"E {gf['costs'][0]:.4g} -> {gf['costs'].min():.6g}; long: converged {long['converged']} "
              f"after {long['iterations']}, max |x - scipy| {np.abs(long['speeds'] - np.maximum(optimum.x, 0)).max():.2e}; "
              f"scipy E {optimum.cost:.6g}")


if __name__ == "__main__":
    main()
