"""Design study of Tactile Regrasp (issue 13): is the value of touch and of regrasping there?

Not the task: the numbers a candidate design of ``TactileRegraspAnalytic-v0`` gives, measured
before it is built, so that its defaults are chosen on physics and checked against the issue's
acceptance lines (value of touch >= 15 %, best never-regrasp >= 10 % below the clairvoyant,
estimate-then-act >= 50 % of the value of touch) rather than tuned after the fact.

The candidate, on the paper's three-finger grasp of a sphere (§III-C; the Regrasp task's
geometry and contact model):

- fingertip 1 (at ``phi = pi/2``, force ``F_1 = 2 F cos(theta)``) carries a GelSight-type pad
  whose stiffness scale and creep time scale are hidden (log-uniform [0.5, 2] and [0.25, 4],
  as in Tactile Preload); fingertips 2-3 are elastic and known;
- the first grasp angle ``theta_0`` is wherever the object could be reached (drawn per
  episode on the grid, observed): picking from clutter, then regrasping for the task;
- **in-hand drift**: fingertips 2-3 are force-controlled, fingertip 1 is the fixed thumb, so
  the object moves toward fingertip 1 by the growth of its pad's indentation ``F_1 / K_n1(t)``
  (creep, Eqs. 14, 19) and by its change when a regrasp changes ``F_1``; the robot localized the
  object at the close (t = 0);
- the **insertion** into a fixture: a known press force ``P`` (observed, realized uniform on
  ``[(1 - spread) P, P]``) along the fixture axis ``psi`` (observed, any direction in the grasp
  plane) after a transport of known duration ``T`` (observed); it succeeds when the grasp holds
  (no separation or slip) and the object's whole displacement in the hand (drift, sag under the
  weight, the press's deflection) minus the robot's correction ``(c_x, c_z)`` stays within the
  fixture's clearance per axis (rotation within its tolerance);
- decisions: keep, regrasp to a grid angle (0.5 s, before the lift), lift; the correction at
  the carry. Reward: success, minus a cycle-time cost ``c_t`` per second and ``c_r`` per regrasp.

References computed per task (a plan is: regrasp at once or not, preload ``t_p``, then insert):

- clairvoyant: the best plan knowing the material (one regrasp at t = 0 suffices when the
  future is known); the correction centres the clearance on the realizable loads, exactly;
- never-regrasp: the best plan knowing the material, kept at ``theta_0``;
- estimate-then-act, ideal: the clairvoyant's plan once two readings (t = 0 and one interval)
  have identified the material: a regrasp can start only then (its upper bound at zero noise);
- blind: the best plan for the prior (Gauss-Legendre quadrature in the logs of the scales), its
  correction one pair on a grid for every material.

Run:  python benchmarks/tactile_regrasp_design.py [--tasks 200] [--seed 0] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np

from visco_gym.constants import GRAVITY
from visco_gym.evaluation import mean_ci
from visco_gym.model import Material
from visco_gym.model.contact import contact_radius_from_g, stiffness_from_contact_radius
from visco_gym.model.grasp import planar_entries
from visco_gym.tasks import common, tactile

MATERIAL = Material.from_dict({"preset": "VHB 4910"})
OTHERS = Material.elastic(359344.0, MATERIAL.nu, "fingertips 2-3 (E(0) of VHB 4910)")
CREEP = "exact"
FINGERTIP_RADIUS = 0.1  # m
THETAS = np.linspace(0.6, 1.3, 15)  # rad, the Regrasp task's grid
PRELOADS = np.array([0.0, 0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0])  # s, candidate preloads
INTERVAL = 0.25  # s, control interval: the readings' spacing
REGRASP_TIME = 0.5  # s
CORRECTION = 3e-3  # m, the correction's range per axis
STIFFNESS, TIME_SCALE = (0.5, 2.0), (0.25, 4.0)

DEFAULTS = {
    "force": (3.0, 10.0),  # N, F of fingertips 2-3
    "press": (5.0, 15.0),  # N, the insertion's press force P (press fits of small parts)
    "spread": 0.5,  # realized press uniform on [(1 - spread) P, P]
    "transport": (0.5, 2.0),  # s, T
    "clearance": 1.5e-4,  # m, per axis (a chamfered fixture's lateral tolerance)
    "rotation": 0.05,  # rad
    "time_cost": 0.05,  # 1/s
    "regrasp_cost": 0.02,
}


def draw_task(rng: np.random.Generator, cfg: dict) -> dict:
    """One episode's observed quantities, its hidden material and its first grasp angle."""
    return {
        "radius": rng.uniform(0.03, 0.05),
        "force": rng.uniform(*cfg["force"]),
        "mass": rng.uniform(0.05, 0.3),
        "friction": rng.uniform(0.5, 1.0),
        "press": rng.uniform(*cfg["press"]),
        "axis": rng.uniform(-math.pi, math.pi),
        "transport": rng.uniform(*cfg["transport"]),
        "initial": int(rng.integers(0, len(THETAS))),
        "stiffness_scale": math.exp(rng.uniform(*np.log(STIFFNESS))),
        "time_scale": math.exp(rng.uniform(*np.log(TIME_SCALE))),
    }


def insertion(task: dict, cfg: dict, scale, gamma, theta, preload) -> tuple:
    """Return the insertion's terms, broadcast over the arguments.

    ``(holds, f_low, f_high, x_0, z_0, b_x, b_z)``: the grasp carries the weight; the realized
    press fractions the contact conditions admit; the displacement in the hand before the press
    (drift plus sag, m) and per unit press fraction (m), per axis.
    """
    r, force, mu, press = task["radius"], task["force"], task["friction"], task["press"]
    radius = 1.0 / (1.0 / FINGERTIP_RADIUS + 1.0 / r)
    cos, sin = np.cos(theta), np.sin(theta)
    force_1 = 2.0 * force * cos
    t_n, t_t = preload + task["transport"], task["transport"]
    g_n = MATERIAL.g_kernel(t_n / gamma, CREEP)
    g_t = MATERIAL.g_kernel(t_t / gamma, CREEP)
    a_1, k_n1, k_t1, k_m1 = tactile.pad_contact(MATERIAL, CREEP, force_1, radius, g_n, g_t, scale)
    force_0 = 2.0 * force * math.cos(THETAS[task["initial"]])
    k_n0 = tactile.pad_contact(MATERIAL, CREEP, force_0, radius, 1.0, 1.0, scale)[1]
    drift = force_1 / k_n1 - force_0 / k_n0  # toward fingertip 1 since the close
    a_2 = contact_radius_from_g(OTHERS, CREEP, force, radius, 1.0)
    k_n2, k_t2, k_m2 = stiffness_from_contact_radius(OTHERS, CREEP, a_2, 1.0, 1.0, 1.0)
    zero = 0.0 * (a_1 + theta + preload)
    contacts = (
        (r + zero, zero, zero - 1.0, zero, k_n1 + zero, k_t1 + zero, k_m1 + zero,
         force_1 + zero, mu + zero, a_1 + zero),
        (-r * cos + zero, -r * sin + zero, cos + zero, sin + zero, k_n2 + zero, k_t2 + zero,
         k_m2 + zero, force + zero, mu + zero, a_2 + zero),
        (-r * cos + zero, r * sin + zero, cos + zero, -sin + zero, k_n2 + zero, k_t2 + zero,
         k_m2 + zero, force + zero, mu + zero, a_2 + zero),
    )  # fmt: skip
    entries = planar_entries(c[:7] for c in contacts)
    weight = (0.0, -task["mass"] * GRAVITY, 0.0)
    axis = (np.cos(task["axis"]) + zero, np.sin(task["axis"]) + zero, zero)
    low, high, d_g, d_1, holds = common.survival_interval(
        entries, contacts, weight, axis, math.inf, cfg["rotation"], total=True,
        tol_z=math.inf, with_holds=True,
    )  # fmt: skip
    f_low = np.maximum(low / press, 1.0 - cfg["spread"])
    f_high = np.minimum(high / press, 1.0)
    return holds, f_low, f_high, drift + d_g[0], d_g[1], press * d_1[0], press * d_1[1]


def success(terms: tuple, cfg: dict, c_x, c_z):
    """Probability over the realized press that the insertion succeeds with the correction."""
    holds, f_low, f_high, x_0, z_0, b_x, b_z = terms
    tol = cfg["clearance"]

    def window(a, b):  # the fractions f with |a + b f| <= tol
        with np.errstate(divide="ignore", invalid="ignore"):
            f_1, f_2 = (-tol - a) / b, (tol - a) / b
        inside = np.abs(a) <= tol
        low = np.where(b > 0, f_1, np.where(b < 0, f_2, np.where(inside, -np.inf, np.inf)))
        high = np.where(b > 0, f_2, np.where(b < 0, f_1, np.where(inside, np.inf, -np.inf)))
        return low, high

    lx, hx = window(x_0 - c_x, b_x)
    lz, hz = window(z_0 - c_z, b_z)
    low = np.maximum(np.maximum(f_low, lx), lz)
    high = np.minimum(np.minimum(f_high, hx), hz)
    return holds * np.clip(high - low, 0.0, None) / cfg["spread"]


def best_correction(terms: tuple, cfg: dict):
    """The correction that centres both axes' clearance on the admitted press fractions."""
    _, f_low, f_high, x_0, z_0, b_x, b_z = terms
    f = np.where(f_low <= f_high, 0.5 * (f_low + f_high), 1.0 - 0.5 * cfg["spread"])
    return (
        np.clip(x_0 + f * b_x, -CORRECTION, CORRECTION),
        np.clip(z_0 + f * b_z, -CORRECTION, CORRECTION),
    )


def references(task: dict, cfg: dict) -> dict:
    """The four references' expected returns on one task."""
    theta, preload = np.meshgrid(THETAS, PRELOADS, indexing="ij")
    moved = np.arange(len(THETAS))[:, None] != task["initial"]
    moved = moved & np.ones_like(preload, dtype=bool)
    cost = cfg["time_cost"] * (preload + task["transport"]) + cfg["regrasp_cost"] * moved
    possible = ~moved | (preload >= REGRASP_TIME - 1e-9)
    terms = insertion(task, cfg, task["stiffness_scale"], task["time_scale"], theta, preload)
    value = np.where(possible, success(terms, cfg, *best_correction(terms, cfg)) - cost, -np.inf)
    identified = np.where(moved, INTERVAL + REGRASP_TIME, INTERVAL) - 1e-9
    scales, weights_s = tactile.log_uniform_nodes(STIFFNESS, 7)
    gammas, weights_g = tactile.log_uniform_nodes(TIME_SCALE, 5)
    s, g = np.meshgrid(scales, gammas, indexing="ij")
    weights = np.outer(weights_s, weights_g)[..., None, None]
    c_x = np.linspace(-1e-3, 2e-3, 61)[:, None]
    c_z = np.linspace(-1e-3, 1e-3, 41)[None, :]
    blind = -np.inf
    for i, j in zip(*np.nonzero(possible), strict=True):
        prior = insertion(task, cfg, s[..., None, None], g[..., None, None], THETAS[i],
                          PRELOADS[j])  # fmt: skip
        averaged = (success(prior, cfg, c_x, c_z) * weights).sum(axis=(0, 1))
        blind = max(blind, float(averaged.max() - cost[i, j]))
    return {
        "clairvoyant": float(value.max()),
        "never_regrasp": float(value[task["initial"]].max()),
        "estimate_then_act_ideal": float(np.where(preload >= identified, value, -np.inf).max()),
        "blind": blind,
    }


def main() -> None:
    """Print (and with ``--json`` write) the references' means over seeded tasks."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tasks", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", help="also write the results to this file")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a default, e.g. --set press=5,15 --set clearance=1.5e-4",
    )
    args = parser.parse_args()
    cfg = dict(DEFAULTS)
    for item in args.set:
        key, _, value = item.partition("=")
        if key not in cfg:
            parser.error(f"--set: unknown key {key!r}; known: {', '.join(cfg)}")
        numbers = tuple(float(v) for v in value.split(","))
        if len(numbers) != (len(cfg[key]) if isinstance(cfg[key], tuple) else 1):
            parser.error(f"--set {key}: expected {cfg[key]!r}-like, got {value!r}")
        cfg[key] = numbers if isinstance(cfg[key], tuple) else numbers[0]
    if args.tasks < 2:
        parser.error(f"--tasks must be at least 2, got {args.tasks}")
    rng = np.random.default_rng(args.seed)
    rows = [references(draw_task(rng, cfg), cfg) for _ in range(args.tasks)]
    table = {key: np.array([row[key] for row in rows]) for key in rows[0]}
    clair = table["clairvoyant"]
    out = {"tasks": args.tasks, "seed": args.seed, "config": cfg}
    for key, values in table.items():
        mean, half = mean_ci(values)
        out[key] = {"mean": mean, "ci95": half}
        if key != "clairvoyant":
            below, half = mean_ci(clair - values)
            out[key]["below_clairvoyant"] = below / float(clair.mean())
            out[key]["below_ci95"] = half / float(clair.mean())
    touch = clair - table["blind"]
    out["estimate_then_act_ideal"]["recovered"] = float(
        (table["estimate_then_act_ideal"] - table["blind"]).mean() / touch.mean()
    )
    for key in table:
        line = f"{key:24s} {out[key]['mean']:.3f} +- {out[key]['ci95']:.3f}"
        if "below_clairvoyant" in out[key]:
            line += (
                f"   {100 * out[key]['below_clairvoyant']:.1f} "
                f"+- {100 * out[key]['below_ci95']:.1f} % below the clairvoyant"
            )
        print(line)
    recovered = 100 * out["estimate_then_act_ideal"]["recovered"]
    print(f"estimate-then-act (ideal) recovers {recovered:.1f} % of the value of touch")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=2)


if __name__ == "__main__":
    main()
