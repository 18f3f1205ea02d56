"""What writing a tactile vector step out by hand would buy, and what its noise costs.

A diagnostic for the vector speed goal (issue 13), which needs a tenth (Tactile Preload) to a
sixth (Tactile Regrasp) of a step's time gone where no single change saves more than ~1 %: does
the step's arithmetic written out as straight-line numpy, without the layers of the
single-source kernels (the backend, the material's closure, the generic grasp and sensor
kernels, the placement's list of conditions), get there? Two parts:

1. **The step written out**, bitwise the same numbers. Native vector environments
   (x``--num-envs``, ``SameStep``) step the same seeded episodes with the same random actions,
   in alternated chunks (each variant first in turn): the task's own step, the task's own again
   (a null comparison: what two equal environments differ by), and three written-out
   variants, each adding to the one before: the reading path (``fused_measure``: the pads'
   creep, contact radius and stiffnesses, the grasp's entries and metrics G1-G3, the reading
   with its Box-Muller noise and quantization; the placement test the task's own), the
   placement test of the carrying environments (its sixteen conditions written into their
   stacks), and the decision and the score (``fused_transition``); for Tactile Regrasp
   (``--env visco_gym/TactileRegraspAnalytic-v0``) its reading path (``fused_measure_regrasp``:
   fingertip 1's hidden pad, the three fingertips' radial stiffness and its metrics, fingertip
   1's shear in closed form, the reading's noise; the insertion test the task's own). Reported
   for each: whether it gives the same observations, rewards and ``info`` as the task's own
   over the first 150 steps (bitwise), the CPU time per step (medians) and the median of the
   paired ratios against the task's own (> 1: faster).
2. **The noise in single precision**: the released noise stream's cost
   (:func:`~visco_gym.tasks.rng.normals_columns`, double precision, the C library's ``log``
   and ``cos``) against the same Box-Muller transform in ``float32`` (numpy's SIMD ``log`` and
   ``cos``) on the same counters, and how far apart their deviates lie. Another noise stream
   would be another task (new ids, other episodes); this measures what it would buy.

The written-out step copies the task's formulas for this measurement only (the default
config: one creeping material, a noisy quantized sensor); if the task changes, part 1 reports
that they no longer agree.

Run:  python benchmarks/fused_step.py [--env ID ...] [--num-envs 1024] [--rounds 40]
      [--chunk 40] [--json out.json]     (default: Tactile Preload alone)
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import time  # noqa: E402

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

import visco_gym  # noqa: E402, F401  (registers the ids)
from visco_gym.constants import GRAVITY  # noqa: E402
from visco_gym.model.backend import NUMPY  # noqa: E402
from visco_gym.tasks import rng  # noqa: E402
from visco_gym.tasks.common import TORSION_FRICTION_FACTOR  # noqa: E402

feasible_block = NUMPY.feasible_block
PRELOAD, REGRASP = "visco_gym/TactilePreloadAnalytic-v0", "visco_gym/TactileRegraspAnalytic-v0"
CHECKED_STEPS = 150


def fused_placement(task):
    """Return ``task.placement`` for a batch with its pads and correction given, written out.

    :func:`~visco_gym.tasks.common.mirror_pads_interval`'s sixteen conditions written straight
    into their stacks (a sign flips exactly: ``x - (-y)`` is ``x + y``) and the grip's margin.
    """
    tol_t, tol_r = task.config["placement"]["translation"], task.config["placement"]["rotation"]

    def placement(p, offset, f_n, t_n, t_t, transport_time, correction, xp, grasp):
        k_n, k_t, k_m, a = grasp
        w, mu, psi = p["half_width"], p["friction"], p["direction"]
        weight = p["mass"] * GRAVITY
        cos, sin = np.cos(psi), np.sin(psi)
        d_theta = -0.5 * offset * cos / (k_t * w * w + k_m)
        d_z = 0.5 * sin / k_t
        d_x = 0.5 * cos / k_n - offset * d_theta
        sag = -0.5 * weight / k_t
        sag_z = sag - -correction
        n = len(d_x)
        lhs, rhs = np.empty((16, n)), np.empty((16, n))
        lhs[0:2] = tol_t
        np.negative(d_x, out=rhs[0])
        rhs[1] = d_x
        np.subtract(tol_t, sag_z, out=lhs[2])
        np.negative(d_z, out=rhs[2])
        np.add(tol_t, sag_z, out=lhs[3])
        rhs[3] = d_z
        lhs[4:6] = tol_r
        np.negative(d_theta, out=rhs[4])
        rhs[5] = d_theta
        normal_b = 0.5 * cos
        twist_arm = (k_t * w) * d_theta
        half_sin = 0.5 * sin
        shear_g = 0.5 * weight
        mu_m = TORSION_FRICTION_FACTOR * mu * a
        friction, twist_friction = mu * f_n, mu_m * f_n
        torque_b = k_m * d_theta
        slip_b, twist_b = mu * normal_b, mu_m * normal_b
        shear_1, shear_2 = twist_arm - half_sin, twist_arm + half_sin
        lhs[[6, 11]] = f_n
        lhs[[8, 10, 13, 15]] = twist_friction
        np.subtract(friction, shear_g, out=lhs[7])
        lhs[14] = lhs[7]
        np.add(friction, shear_g, out=lhs[9])
        lhs[12] = lhs[9]
        rhs[6] = normal_b
        np.negative(normal_b, out=rhs[11])
        np.subtract(slip_b, shear_1, out=rhs[7])
        np.subtract(twist_b, torque_b, out=rhs[8])
        np.add(slip_b, shear_1, out=rhs[9])
        np.add(twist_b, torque_b, out=rhs[10])
        np.subtract(-slip_b, shear_2, out=rhs[12])
        np.subtract(-twist_b, torque_b, out=rhs[13])
        np.add(-slip_b, shear_2, out=rhs[14])
        np.add(-twist_b, torque_b, out=rhs[15])
        low, high = feasible_block(lhs, rhs)
        margin = np.minimum(np.minimum(f_n, friction - shear_g), twist_friction)
        return {
            "placement_low": low,
            "placement_high": high,
            "holds": 1.0 * (margin >= 0),
            "sag": -sag,
            "correction": correction,
        }

    return placement


def _written_out_kernels(task, deviates):
    """Return ``(pad, noisy)``: the sensed pad and the reading's noise, written out.

    ``pad(params, force, t_n, t_t, radius)``: ``(a, K_n, K_t, K_m)`` of the episode's hidden
    pad at the ages (Eqs. 11, 13-15); ``noisy(reading, params, tick)``: the reading with its
    ``deviates`` Box-Muller deviates and its quantization, in place.
    """
    m, creep = task.material, task.creep
    if creep != "exact" or m.is_elastic or len(getattr(task, "materials", ())) > 1:
        raise SystemExit("fused_step: written for the default config (one creeping material)")
    sensor = task.sensor
    if not (sensor._noisy and sensor._quantized_all and sensor.deviates_per_reading == deviates):
        raise SystemExit("fused_step: written for the default sensor (noisy, quantized)")
    nu, e0, inv_eg = m.nu, m.initial_modulus(creep), 1.0 / m.e_glassy
    spectrum = m._spectrum_floats
    radius_factor, radius_den = 3.0 * (1.0 - nu**2), 4.0 * e0
    shear0 = e0 / (2.0 * (1.0 + nu))
    noise, quantum = sensor._noise_columns

    def pad(params, force, t_n, t_t, radius):
        scale = params["stiffness_scale"]
        ages = np.array((t_n, t_t)) / params["time_scale"]
        compliance = None
        for lam_k, c_k in spectrum:
            term = c_k * np.expm1(-lam_k * ages)
            compliance = inv_eg - term if compliance is None else compliance - term
        g_n, g_t = inv_eg / compliance
        a = np.cbrt(radius_factor * (force / scale) * radius / radius_den) / np.sqrt(g_n)
        k_n = 2.0 * a * (e0 * g_n) / (1.0 - nu**2) * scale
        k_t = 4.0 * a * (shear0 * g_t) / (2.0 - nu) * scale
        k_m = (16.0 / 3.0) * (a * a * a) * (shear0 * g_t) * scale
        return a, k_n, k_t, k_m

    def noisy(reading, params, tick):
        start = (float(deviates) * tick).astype(np.uint64)
        z = rng.normals_columns(params["noise_key"].astype(np.uint64), start, deviates)
        reading += np.multiply(z, noise, out=z)
        reading /= quantum
        np.rint(reading, out=reading)
        reading *= quantum
        return reading

    return pad, noisy


def _metrics(d1, d2, d3, k22):
    """G1-G3 of a planar grasp stiffness with ``K_xz = 0`` from its pivots, written out.

    ``d1 = K_xx``, ``d2 = K_zz`` (the force block diagonal), ``d3`` the moment's pivot and
    ``k22 = K_theta theta``: :func:`~visco_gym.model.grasp.planar_metrics`' operations.
    """
    det_ff = np.abs(d1 * d2)
    k_mm = np.abs(k22)
    sigma_max = np.abs(0.5 * (d1 + d2)) + np.abs(0.5 * (d1 - d2))
    return (
        np.cbrt(np.abs(d1 * d2 * d3)),
        np.sqrt(det_ff / sigma_max * k_mm),
        np.sqrt(det_ff) / k_mm,
    )


def fused_measure(task):
    """Return Tactile Preload's ``measure(params, decision, xp)`` with its reading written out."""
    pad, noisy = _written_out_kernels(task, 8)
    inv_r_f = 1.0 / task.config["fingertip_radius"]

    def measure(params, decision, xp):
        carry, lifted = decision["carry"], decision["state"]["lifted"]
        t_t = lifted * decision["held"] + carry * decision["transport_time"]
        t = decision["preload"] + t_t
        force, offset = decision["force"], decision["offset"]
        a, k_n, k_t, k_m = pad(params, force, t, t_t, 1.0 / (inv_r_f + params["curvature"]))
        # the mirror pads' grasp stiffness and its metrics (pivots k00, k11, k22 - k02^2 / k00)
        w = params["half_width"]
        k_n_x = k_n * offset
        normal, tangential = k_n_x * offset, k_t * w * w
        k00, k02, k11 = 2.0 * k_n, 2.0 * k_n_x, 2.0 * k_t
        k22 = normal + tangential + k_m + normal + tangential + k_m
        g1, g2, g3 = _metrics(k00, k11, k22 - k02 * (k02 / k00), k22)
        # the reading: each quantity for both pads, the noise, the quantization
        reading = np.empty((8, len(force)))
        reading[0] = reading[1] = force / k_n
        reading[2] = reading[3] = a
        reading[4] = reading[5] = lifted * params["mass"] * GRAVITY / (2.0 * k_t)
        reading[6] = reading[7] = force
        noisy(reading, params, decision["state"]["step"] - 1.0)
        return {
            "G1": g1,
            "G2": g2,
            "G3": g3,
            "K_n": k_n,
            "K_t": k_t,
            "contact_radius": a,
            "reading": reading,
            "time": t,
            **task._placement_outcome(params, decision, (k_n, k_t, k_m, a), xp),
        }

    return measure


def fused_measure_regrasp(task):
    """Return Tactile Regrasp's ``measure(params, decision, xp)`` with its reading written out.

    Fingertip 1's hidden pad, the three fingertips' radial grasp stiffness and its metrics
    (``K_xz = K_x theta = 0``: pivots ``K_xx``, ``K_zz``, ``K_theta theta - K_z theta^2 /
    K_zz``), fingertip 1's shear in closed form, the reading's noise; the insertion test the
    task's own.
    """
    pad, noisy = _written_out_kernels(task, 4)
    cos_grid, sin_grid = task._cos_grid, task._sin_grid
    hold_excess, hold_cbrt = task._hold_excess, task._hold_cbrt

    def measure(params, decision, xp):
        state = decision["state"]
        insert, lifted = decision["insert"], state["lifted"]
        t_t = lifted * state["held"] + insert * params["transport"]
        t = state["preload"] + t_t
        sliding = 1.0 - decision["arrived"]
        fraction = 1.0 + sliding * hold_excess
        scale = np.where(sliding > 0, hold_cbrt, 1.0)
        r, mu = params["radius"], params["friction"]
        i = state["theta_index"].astype(np.intp)
        cos, sin = cos_grid[i], sin_grid[i]
        force = params["force"] * fraction
        force_1 = 2.0 * force * cos
        a_1, k_n1, k_t1, k_m1 = pad(params, force_1, t, t_t, params["effective_radius"])
        a_2, k_n2 = params["elastic_contact_radius"] * scale, params["elastic_k_n"] * scale
        k_t2, k_m2 = params["elastic_k_t"] * scale, params["elastic_k_m"] * fraction
        cos_2, sin_2 = cos * cos, sin * sin
        k_xx = k_n1 + 2.0 * (k_n2 * cos_2 + k_t2 * sin_2)
        k_zz = k_t1 + 2.0 * (k_n2 * sin_2 + k_t2 * cos_2)
        k_zt = r * (2.0 * k_t2 * cos - k_t1)
        k_tt = r * r * (k_t1 + 2.0 * k_t2) + k_m1 + 2.0 * k_m2
        entries = (k_xx, 0.0, 0.0, k_zz, k_zt, k_tt)
        g1, g2, g3 = _metrics(k_xx, k_zz, k_tt - k_zt * (k_zt / k_zz), k_tt)
        reading = np.empty((4, len(force)))
        reading[0] = force_1 / k_n1
        reading[1] = a_1
        reading[2] = lifted * (
            params["mass"] * GRAVITY * (r * k_zt + k_tt) / (k_zz * k_tt - k_zt * k_zt)
        )
        reading[3] = force_1
        noisy(reading, params, state["step"])
        contacts = (
            (r, 0.0, -1.0, 0.0, k_n1, k_t1, k_m1, force_1, mu, a_1),
            (-r * cos, -r * sin, cos, sin, k_n2, k_t2, k_m2, force, mu, a_2),
        )
        drift = force_1 / k_n1 - params["initial_indentation"]
        return {
            "G1": g1,
            "G2": g2,
            "G3": g3,
            "K_n": k_n1,
            "K_t": k_t1,
            "contact_radius": a_1,
            "drift": drift,
            "reading": reading,
            "time": t,
            **task._insertion_outcome(params, decision, entries, contacts, drift, xp),
        }

    return measure


def fused_transition(task):
    """Return ``transition`` of ``task`` written out: its decision, the measure, its score."""
    measure = fused_measure(task)
    bounds, dt, sensor = task.action_bounds, task.dt, task.sensor
    time_cost, crush_cost = task.config["reward"]["time_cost"], task.config["reward"]["crush_cost"]
    success_reward = task.config["reward"]["success"]
    lift_at = (task.max_preload_steps - 0.5) * dt
    carry_at = (task.max_hold_steps - 0.5) * dt
    fields = sensor.fields[:-1]

    def to_range(u, key):
        low, high = bounds[key]
        return low + (u + 1.0) * (0.5 * (high - low))

    def transition(params, state, unit_action, xp):
        k, lifted = state["step"], state["lifted"]
        closing = k == 0
        close = 1.0 * closing
        go = 1.0 * (unit_action[0] >= 0.0)
        offset = np.where(closing, to_range(unit_action[3], "offset"), state["offset"])
        force = np.where(closing, to_range(unit_action[4], "force"), state["force"])
        preload, held = state["preload"], state["held"]
        preloading = (1.0 - close) * (1.0 - lifted)
        lift = preloading * np.maximum(go, preload >= lift_at)
        wait = preloading - lift
        carry = lifted * np.maximum(go, held >= carry_at)
        hold = lifted - carry
        transport_time = to_range(unit_action[1], "transport_time")
        correction = to_range(unit_action[2], "correction")
        preload, held = preload + wait * dt, held + hold * dt
        new_state = dict(state)
        new_state.update(
            step=k + 1.0,
            lifted=lifted + lift,
            preload=preload,
            held=held,
            offset=offset,
            force=force,
        )
        excess = np.maximum(force / params["crush_force"] - 1.0, 0.0)
        decision = {
            "state": new_state,
            "carry": carry,
            "preload": preload,
            "held": held,
            "transport_time": transport_time,
            "correction": correction,
            "offset": offset,
            "force": force,
        }
        costs = (
            time_cost * ((wait + hold) * dt + carry * transport_time),
            close * (crush_cost * excess * excess),
        )
        measured = measure(params, decision, xp)
        sensor.push(new_state, sensor.normalized(measured["reading"], measured["time"], xp), xp)
        info = dict(measured)
        del info["reading"]
        info.update(zip(fields, measured["reading"], strict=True))
        placed = carry * measured["placed"]
        success = success_reward * placed
        reward = success - costs[0] - costs[1]
        t_tr = carry * transport_time
        t_n = preload + held + t_tr
        t_t = new_state["lifted"] * (held + t_tr)
        info.update(
            {
                "success": success,
                "time_cost": costs[0],
                "crush_cost": costs[1],
                "reward": reward,
                "survived": placed,
                "dropped": carry * measured["dropped"],
                "lifted": new_state["lifted"],
                "t_n": t_n,
                "t_t": t_t,
                "t_m": t_t,
                "time_used": t_n,
                "preload": preload,
                "held": held,
                "transport_time": t_tr,
                "correction": carry * correction,
                "offset": offset,
                "force": force,
            }
        )
        return new_state, reward, carry, False, info

    return transition


# each id's variants: the task's own first, then a null copy, then the written-out ones
VARIANTS = {
    PRELOAD: ("task", "task again", "reading", "reading+test", "transition"),
    REGRASP: ("task", "task again", "reading"),
}
LABELS = {
    "task again": "the task's again (null)",
    "reading": "reading path written out",
    "reading+test": "+ the placement test",
    "transition": "+ decision and score",
}


def _vector_env(env_id: str, num_envs: int, variant: str):
    env = gym.make_vec(
        env_id,
        num_envs=num_envs,
        vectorization_mode="vector_entry_point",
        autoreset_mode="SameStep",
    )
    task = env.unwrapped.task
    # instance attributes: the task's own methods call them
    if variant in ("reading+test", "transition"):
        task.placement = fused_placement(task)
    if variant == "transition":
        task.transition = fused_transition(task)
    elif variant.startswith("reading"):
        task.measure = (fused_measure if env_id == PRELOAD else fused_measure_regrasp)(task)
    return env


def _same(a, b) -> bool:
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, tuple | list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    return np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True)


def fused_comparison(env_id: str, num_envs: int, rounds: int, chunk: int) -> dict:
    """Whole vector steps of the task's own step and of each of its :data:`VARIANTS`."""
    variants = VARIANTS[env_id]
    envs = [_vector_env(env_id, num_envs, variant) for variant in variants]
    shape = envs[0].action_space.shape
    actions = np.random.default_rng(0).uniform(-1, 1, (CHECKED_STEPS, *shape)).astype(np.float32)
    outs = [env.reset(seed=0) for env in envs]
    same = [_same(outs[0], out) for out in outs[1:]]
    for action in actions:
        steps = [env.step(action) for env in envs]
        same = [ok and _same(steps[0], out) for ok, out in zip(same, steps[1:], strict=True)]
    chunks = np.random.default_rng(1).uniform(-1, 1, (chunk, *shape)).astype(np.float32)
    times = [[] for _ in envs]
    for r in range(rounds):
        for side in np.roll(np.arange(len(envs)), r):  # each variant first in turn
            env = envs[side]
            start = time.process_time()
            for action in chunks:
                env.step(action)
            times[side].append((time.process_time() - start) / chunk)
    out = {"task_us": 1e6 * float(np.median(times[0]))}
    for variant, ok, own in zip(variants[1:], same, times[1:], strict=True):
        ratios = np.array(times[0]) / np.array(own)
        out[variant] = {
            "same_numbers": bool(ok),
            "us": 1e6 * float(np.median(own)),
            "ratio": float(np.median(ratios)),
            "ratio_quartiles": [float(q) for q in np.quantile(ratios, [0.25, 0.75])],
        }
    return out


def normals_float32(keys: np.ndarray, start: np.ndarray, count: int) -> np.ndarray:
    """:func:`~visco_gym.tasks.rng.normals_columns`' transform in ``float32`` (not released)."""
    bits = keys + start // np.uint64(2) + np.arange(count // 2, dtype=np.uint64)[:, None]
    rng._splitmix64_array(bits, out=bits)
    low = (bits & np.uint64(rng._LOW_32)).astype(np.float32)
    bits >>= rng._S32
    radius = bits.astype(np.float32)
    radius *= np.float32(rng._TO_UNIT_32)
    np.subtract(np.float32(1.0), radius, out=radius)
    np.log(radius, out=radius)
    radius *= np.float32(-2.0)
    np.sqrt(radius, out=radius)
    cos = low * np.float32(rng._TWO_PI * rng._TO_UNIT_32)
    np.cos(cos, out=cos)
    sin = cos * cos
    np.subtract(np.float32(1.0), sin, out=sin)
    np.sqrt(sin, out=sin)
    np.copysign(sin, np.float32(2.0**31) - low, out=sin)
    out = np.empty((count, len(keys)), dtype=np.float32)
    np.multiply(radius, cos, out=out[0::2])
    np.multiply(radius, sin, out=out[1::2])
    return out


def noise_comparison(num_envs: int, rounds: int) -> dict:
    """The released (double) noise of a step's readings against a float32 transform."""
    keys = np.random.default_rng(2).integers(0, 2**53, num_envs).astype(np.uint64)
    start = (8 * np.random.default_rng(3).integers(0, 20, num_envs)).astype(np.uint64)
    double = rng.normals_columns(keys, start, 8)
    single = normals_float32(keys, start, 8)
    times = [[], []]
    for _ in range(rounds):
        for side, draw in enumerate((rng.normals_columns, normals_float32)):
            begin = time.process_time()
            for _ in range(50):
                draw(keys, start, 8)
            times[side].append((time.process_time() - begin) / 50)
    return {
        "double_us": 1e6 * float(np.median(times[0])),
        "float32_us": 1e6 * float(np.median(times[1])),
        "largest_difference": float(np.max(np.abs(double - single))),
    }


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--num-envs", type=int, default=1024)
    parser.add_argument("--rounds", type=int, default=40)
    parser.add_argument("--chunk", type=int, default=40)
    parser.add_argument(
        "--env", action="append", choices=list(VARIANTS), help="these ids (default: Preload's)"
    )
    parser.add_argument("--json", help="also write the results to this file")
    args = parser.parse_args(argv)
    if args.num_envs < 1 or args.rounds < 1 or args.chunk < 1:
        parser.error("--num-envs, --rounds and --chunk must be positive")
    results = {}
    for env_id in args.env or [PRELOAD]:
        fused = results[env_id] = fused_comparison(env_id, args.num_envs, args.rounds, args.chunk)
        print(f"{env_id}  x{args.num_envs}, SameStep, {args.rounds} rounds of {args.chunk} steps")
        print(f"  the task's step            {fused['task_us']:7.0f} us (median)")
        for variant in VARIANTS[env_id][1:]:
            row = fused[variant]
            low, high = row["ratio_quartiles"]
            print(
                f"  {LABELS[variant]:<26} {row['us']:7.0f} us, paired ratio "
                f"x{row['ratio']:.3f} (quartiles {low:.3f}-{high:.3f}); the same numbers over "
                f"the first {CHECKED_STEPS} steps: {row['same_numbers']}"
            )
    noise = noise_comparison(args.num_envs, args.rounds)
    print(f"the noise of {args.num_envs} readings (8 deviates each), medians:")
    print(f"  released, double    {noise['double_us']:7.1f} us")
    print(f"  float32 transform   {noise['float32_us']:7.1f} us")
    print(f"  largest difference of a deviate: {noise['largest_difference']:.2e}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"num_envs": args.num_envs, "steps": results, "noise": noise}, f)


if __name__ == "__main__":
    main()
