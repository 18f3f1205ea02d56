"""How precisely Tactile Regrasp's observation determines the best insertion correction.

A diagnostic of the learning problem, not of a policy: seeded tasks are played by a fixed plan
(keep ``--wait`` intervals at the first grasp, lift, then insert), and an MLP (two tanh layers
of 256) is fitted by least squares to the best correction for the episode's true material
(``task.best_correction`` at the insertion's angle and ages) from the observation the policy
has when it inserts. The held-out median error says what a policy could reach from its
observations by regression alone; the fixture's clearance is 0.15 mm per axis.

Measured 2026-12-18 (the defaults: 25,000 training tasks, 5,000 held out, 60 epochs; the best
correction's spread over tasks 0.50 mm per axis): after one interval 0.020 mm in x and
0.014 mm in z (both within 0.05 mm on 82 % of tasks, within 0.1 mm on 96 %); lifting at once
0.100 mm in x, 0.017 mm in z (22 %, 48 %): the reading after the first interval is what fixes
the time scale of the creep and with it the drift to come.

Run:  python benchmarks/tactile_regrasp_correction.py [--wait 0 1] [--tasks 30000]
"""

from __future__ import annotations

import argparse
import json

import gymnasium as gym
import numpy as np

import visco_gym  # noqa: F401  (registers the ids)

KEEP = np.array([-1.0, 0.0, 0.0, 0.0], dtype=np.float32)
LIFT = np.array([1.0, 0.0, 0.0, 0.0], dtype=np.float32)


def dataset(wait: int, tasks: int) -> tuple[np.ndarray, np.ndarray]:
    """Observations at the insertion and the best corrections (mm) of ``tasks`` seeded tasks."""
    env = gym.make("visco_gym/TactileRegraspAnalytic-v0")
    base, task = env.unwrapped, env.unwrapped.task
    observations, corrections = [], []
    for seed in range(tasks):
        obs, _ = env.reset(seed=seed)
        params = base.params
        for _ in range(wait):
            obs, *_ = env.step(KEEP)
        obs, *_ = env.step(LIFT)
        state = base.state
        terms = task.plan_terms(params, state["theta_index"], state["preload"], state["held"])
        observations.append(obs)
        corrections.append([1e3 * float(c) for c in task.best_correction(terms)])
    env.close()
    return np.array(observations, dtype=np.float32), np.array(corrections)


def fit(x: np.ndarray, y: np.ndarray, held_out: int, epochs: int, seed: int = 0) -> np.ndarray:
    """Fit the MLP on all but the last ``held_out`` rows; return their absolute errors (mm)."""
    import torch

    torch.manual_seed(seed)
    torch.set_num_threads(1)
    n = len(x) - held_out
    mu, sd = x[:n].mean(0), x[:n].std(0) + 1e-8
    y_mu, y_sd = y[:n].mean(0), y[:n].std(0)
    xt = torch.tensor((x - mu) / sd)
    yt = torch.tensor((y[:n] - y_mu) / y_sd, dtype=torch.float32)
    net = torch.nn.Sequential(
        torch.nn.Linear(x.shape[1], 256),
        torch.nn.Tanh(),
        torch.nn.Linear(256, 256),
        torch.nn.Tanh(),
        torch.nn.Linear(256, 2),
    )
    optimizer = torch.optim.Adam(net.parameters(), 1e-3)
    for _ in range(epochs):
        for batch in torch.randperm(n).split(256):
            loss = ((net(xt[batch]) - yt[batch]) ** 2).mean()
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
    with torch.no_grad():
        predicted = net(xt[n:]).numpy() * y_sd + y_mu
    return np.abs(predicted - y[n:])


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--wait", nargs="+", type=int, default=[0, 1])
    parser.add_argument("--tasks", type=int, default=30_000)
    parser.add_argument("--held-out", type=int, default=5_000)
    parser.add_argument("--epochs", type=int, default=60)
    args = parser.parse_args(argv)
    if not 0 < args.held_out < args.tasks:
        parser.error(f"--held-out must be in (0, --tasks), got {args.held_out}")
    out = {}
    for wait in args.wait:
        x, y = dataset(wait, args.tasks)
        error = fit(x, y, args.held_out, args.epochs)
        out[f"wait_{wait}"] = {
            "best_correction_std_mm": y.std(0).tolist(),
            "median_error_mm": np.median(error, 0).tolist(),
            "within_0.05_mm": float(np.mean((error < 0.05).all(1))),
            "within_0.1_mm": float(np.mean((error < 0.1).all(1))),
        }
        print(json.dumps({f"wait_{wait}": out[f"wait_{wait}"]}))
    return out


if __name__ == "__main__":
    main()
