"""Mutation check: deliberate bugs, one at a time; the test suite must fail for every one.

Each mutation replaces one piece of code (it must occur exactly once) in a fresh copy of the
tracked files, then runs the tests that should catch it (a part of the suite, to keep the run
short: if they fail, the suite fails). A mutation that every selected test survives is a hole in
the suite. Prints a table (mutation, caught or not, the first failing tests) and exits 1 if any
mutation survived.

Run:  python benchmarks/mutations.py [--only NAME ...] [--json out.json]
(about 10 minutes on the 2-core machine)
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Mutation:
    """One deliberate bug: ``old`` replaced by ``new`` in ``path``; ``tests`` should fail."""

    name: str
    path: str
    old: str
    new: str
    tests: tuple[str, ...]


MUTATIONS = (
    Mutation(
        "tangential stiffness: (2 - nu) -> (2 + nu)",
        "visco_gym/model/contact.py",
        "k_t = 4.0 * a * (shear0 * g_t) / (2.0 - nu)",
        "k_t = 4.0 * a * (shear0 * g_t) / (2.0 + nu)",
        ("tests/model/test_contact.py",),
    ),
    Mutation(
        "a sign flipped in the survival test's normal force",
        "visco_gym/tasks/common.py",
        "(f_n - k_n * en_g, -k_n * en_1),",
        "(f_n + k_n * en_g, -k_n * en_1),",
        # (a no-op for Preload: a vertical weight between vertical pads deforms no normal)
        ("tests/tasks/test_preload.py", "tests/tasks/test_regrasp.py"),
    ),
    Mutation(
        "a wrong age: the preload not counted in the normal age",
        "visco_gym/tasks/preload.py",
        "        t_n = preload + hold\n",
        "        t_n = hold + 0.0 * preload\n",
        ("tests/tasks/test_preload.py", "tests/envs/test_golden.py"),
    ),
    Mutation(
        "survival always true (Preload)",
        "visco_gym/tasks/preload.py",
        'survived = (p >= state["survival_low"]) & (p <= state["survival_high"])',
        'survived = (p >= state["survival_low"]) | True',
        ("tests/tasks/test_preload.py", "tests/envs/test_golden.py"),
    ),
    Mutation(
        "the expected-survival wrapper returns 0",
        "visco_gym/wrappers.py",
        'reward = reward - info["survival"] + float(test["survival"])',
        'reward = reward - info["survival"] + 0.0 * float(test["survival"])',
        ("tests/agents/test_wrappers.py",),
    ),
    Mutation(
        "the vector env reuses one seed for every environment",
        "visco_gym/envs/analytic.py",
        "keys = np.arange(self.num_envs, dtype=np.uint64) + np.uint64(first)",
        "keys = 0 * np.arange(self.num_envs, dtype=np.uint64) + np.uint64(first)",
        ("tests/envs/test_analytic_envs.py",),
    ),
    Mutation(
        "a new seed keeps the episodes the vector env drew ahead for the old one",
        "visco_gym/envs/analytic.py",
        "        self._queue = None  # the episodes ahead are the new seeds'",
        "        pass  # the episodes ahead are the new seeds'",
        ("tests/envs/test_analytic_envs.py",),
    ),
    Mutation(
        "a vector env's restart writes into the arrays the step's info holds",
        "visco_gym/envs/analytic.py",
        "if id(value := state[key]) not in shown",
        "if id(value := state[key]) not in ()",
        ("tests/envs/test_analytic_envs.py",),
    ),
    Mutation(
        "a SameStep restart hands out another restarted episode's first observation",
        "visco_gym/envs/analytic.py",
        'start = queue["start"].take(rows, axis=0) if "start" in queue else None',
        'start = queue["start"].take(rows[::-1], axis=0) if "start" in queue else None',
        ("tests/envs/test_analytic_envs.py::test_native_vector_env_equals_single_envs",),
    ),
    Mutation(
        "a vector env's restart writes into the parameters a reset's info holds",
        "visco_gym/envs/analytic.py",
        "self._block_free = False  # the info below holds it",
        "self._block_free = True  # the info below holds it",
        ("tests/envs/test_analytic_envs.py",),
    ),
    Mutation(
        "the fast-forward skips the jump of the object",
        "visco_gym/sim/episode.py",
        "d = np.subtract(after, before)",
        "d = 0.0 * np.subtract(after, before)",
        ("tests/envs/test_golden.py", "tests/sim/test_creep.py"),
    ),
    Mutation(
        "regrasps cost nothing",
        "visco_gym/tasks/regrasp.py",
        'regrasp_cost = cfg_r["regrasp_cost"] * regrasp',
        'regrasp_cost = 0.0 * cfg_r["regrasp_cost"] * regrasp',
        (
            "tests/envs/test_golden.py",
            "tests/optimum/test_regrasp_optimum.py",
            "tests/envs/test_analytic_envs.py",
        ),
    ),
    Mutation(
        "the DP's perturbation hazard off by one",
        "visco_gym/optimum/regrasp.py",
        "return 1.0 / (d_max - j + 1) if d_min <= j <= d_max else 0.0",
        "return 1.0 / (d_max - j + 2) if d_min <= j <= d_max else 0.0",
        ("tests/optimum/test_regrasp_optimum.py",),
    ),
    Mutation(
        "the creep feed-forward of held fingers with the wrong sign",
        "visco_gym/sim/episode.py",
        "b + f * (1.0 / pad[0] - 1.0 / k0)",
        "b - f * (1.0 / pad[0] - 1.0 / k0)",
        ("tests/envs/test_golden.py", "tests/sim/test_creep.py"),
    ),
    Mutation(
        "the torsional friction of a soft contact doubled",
        "visco_gym/tasks/common.py",
        "TORSION_FRICTION_FACTOR = 3.0 * math.pi / 16.0",
        "TORSION_FRICTION_FACTOR = 3.0 * math.pi / 8.0",
        ("tests/tasks/test_preload.py", "tests/tasks/test_regrasp.py", "tests/envs/test_golden.py"),
    ),
    Mutation(
        "every episode of an environment draws the same task",
        "visco_gym/tasks/rng.py",
        "base = _splitmix64_int((_splitmix64_int(seed & _MASK) + episode) & _MASK)",
        "base = _splitmix64_int((_splitmix64_int(seed & _MASK) + 0 * episode) & _MASK)",
        ("tests/envs/test_analytic_envs.py", "tests/envs/test_golden.py"),
    ),
    Mutation(
        "observations scaled onto [-1, 3] instead of [-1, 1]",
        "visco_gym/tasks/common.py",
        "return 2.0 * (value - low) / (high - low) - 1.0",
        "return 4.0 * (value - low) / (high - low) - 1.0",
        ("tests/envs/test_analytic_envs.py",),
    ),
    Mutation(
        "the simulated pads' stiffness from the wrong age (t_t for t_n)",
        "visco_gym/sim/episode.py",
        "k = self.stiffness(np.maximum(forces, 1e-9), t_n[:, None], t_t[:, None])",
        "k = self.stiffness(np.maximum(forces, 1e-9), t_t[:, None], t_t[:, None])",
        ("tests/sim/test_creep.py",),
    ),
    Mutation(
        "the hidden stiffness scale enters the contact radius as s^(+1/3)",
        "visco_gym/tasks/tactile.py",
        "a = contact_radius_from_g(material, creep, force / scale, radius, g_n, xp)",
        "a = contact_radius_from_g(material, creep, force * scale, radius, g_n, xp)",
        ("tests/tasks/test_tactile_preload.py",),
    ),
    Mutation(
        "the shear reading from one pad's stiffness instead of both",
        "visco_gym/tasks/tactile_preload.py",
        'shear = lifted * params["mass"] * GRAVITY / (2.0 * k_t)',
        'shear = lifted * params["mass"] * GRAVITY / k_t',
        ("tests/tasks/test_tactile_preload.py",),
    ),
    Mutation(
        "the placed load tested against the survived interval's lower end only",
        "visco_gym/tasks/tactile_preload.py",
        "inside = 1.0 * (load >= low) * (load <= high)",
        "inside = 1.0 * (load >= low)",
        ("tests/tasks/test_tactile_preload.py",),
    ),
    Mutation(
        "the placement correction raises the fixture instead of lowering it",
        "visco_gym/tasks/tactile_preload.py",
        "low, high, d_g, _, holds = interval(-correction, with_holds=True)",
        "low, high, d_g, _, holds = interval(correction, with_holds=True)",
        ("tests/tasks/test_tactile_preload.py",),
    ),
    Mutation(
        "the plan searches' pattern search left out (the gradient refinement alone)",
        "visco_gym/optimum/tactile_preload.py",
        "ZOOM_LEVELS = 12",
        "ZOOM_LEVELS = 0",
        (
            "tests/optimum/test_tactile_preload_references.py::"
            "test_clairvoyant_plan_is_the_brute_force_optimum_where_it_lies_on_a_kink",
        ),
    ),
    Mutation(
        "the blind plan searched from 3 starts (its prior average has many local optima)",
        "visco_gym/optimum/tactile_preload.py",
        "BLIND_STARTS = 10",
        "BLIND_STARTS = 3",
        (
            "tests/optimum/test_tactile_preload_references.py::"
            "test_blind_plan_is_the_brute_force_optimum_of_its_prior_average",
        ),
    ),
    Mutation(
        "the material fit never estimates the time scale",
        "visco_gym/optimum/tactile_preload.py",
        "identified = time_identified(readings) and g_high > g_low",
        "identified = False",
        (
            "tests/optimum/test_tactile_preload_references.py::"
            "test_the_fit_recovers_the_time_scale_within_1_percent_from_the_first_readings",
        ),
    ),
    Mutation(
        "the in-hand drift of fingertip 1's creep left out",
        "visco_gym/tasks/tactile_regrasp.py",
        'return pad_1[7] / pad_1[4] - params["initial_indentation"]',
        "return 0.0 * pad_1[4]",
        ("tests/tasks/test_tactile_regrasp.py",),
    ),
    Mutation(
        "the elastic fingertips' torsional stiffness scaled like the others during a move",
        "visco_gym/tasks/tactile_regrasp.py",
        "k_n2 * scale, k_t2 * scale, k_m2 * fraction",
        "k_n2 * scale, k_t2 * scale, k_m2 * scale",
        ("tests/tasks/test_tactile_regrasp.py",),
    ),
    Mutation(
        "the realized press tested against the admitted fractions' lower end only",
        "visco_gym/tasks/tactile_regrasp.py",
        '"inserted": terms["holds"] * (f >= low) * (f <= high),',
        '"inserted": terms["holds"] * (f >= low),',
        ("tests/tasks/test_tactile_regrasp.py",),
    ),
    Mutation(
        "the lift may wait past the preload limit",
        "visco_gym/optimum/tactile_regrasp.py",
        "latest = np.maximum(task.max_preload_steps, earliest)",
        "latest = np.maximum(task.max_preload_steps + 2, earliest)",
        ("tests/optimum/test_tactile_regrasp_references.py",),
    ),
    Mutation(
        "the Tactile Regrasp fit never estimates the time scale",
        "visco_gym/optimum/tactile_regrasp.py",
        "identified = time_identified(readings)",
        "identified = False",
        (
            "tests/optimum/test_tactile_regrasp_references.py::"
            "test_the_fit_recovers_the_time_scale_within_1_percent_from_the_first_readings",
        ),
    ),
    Mutation(
        "a slip condition's load per newton with the wrong sign (Tactile Regrasp's insertion)",
        "visco_gym/tasks/common.py",
        "(slip_a - shear_g, slip_b - shear_1),",
        "(slip_a - shear_g, slip_b + shear_1),",
        (
            "tests/tasks/test_tactile_regrasp.py::"
            "test_insertion_bounded_by_the_contacts_equals_direct_checks",
        ),
    ),
    Mutation(
        "a single environment's readings saturate at 0.9 instead of 1",
        "visco_gym/tasks/tactile.py",
        "                out.append(x if -1.0 <= x <= 1.0 else (-1.0 if x < -1.0 else 1.0))",
        "                out.append(x if -1.0 <= x <= 1.0 else (-1.0 if x < -1.0 else 0.9))",
        (
            "tests/tasks/test_tactile_preload.py::"
            "test_readings_map_onto_the_sensor_range_and_saturate_beyond_it",
        ),
    ),
    Mutation(
        "a single environment's prepared noise one reading late",
        "visco_gym/tasks/tactile.py",
        "                z = prepared[start : start + count]\n",
        "                z = prepared[start + count : start + 2 * count]\n",
        ("tests/tasks/test_tactile_preload.py::test_prepared_noise_is_the_noise_a_reading_draws",),
    ),
    Mutation(
        "a single environment's block of episodes drawn from the block's second episode on",
        "visco_gym/envs/analytic.py",
        "            counters = np.arange(first, first + size, dtype=np.uint64)\n",
        "            counters = np.arange(first + 1, first + 1 + size, dtype=np.uint64)\n",
        (
            "tests/envs/test_analytic_envs.py::"
            "test_a_single_env_draws_its_episodes_in_doubling_blocks_and_they_are_the_scalar_draws",
            "tests/envs/test_golden.py",
        ),
    ),
    Mutation(
        "a batch's sensor-noise deviates with half the variance (-log u instead of -2 log u)",
        "visco_gym/tasks/rng.py",
        "    radius *= -2.0\n",
        "    radius *= -1.0\n",
        ("tests/tasks/test_rng.py",),
    ),
    Mutation(
        "a partly quantized batch reading rounds its unquantized quantities too",
        "visco_gym/tasks/tactile.py",
        "values = np.where(quantum > 0, quantum * np.round(values / self._safe_quantum), values)",
        "values = np.where(quantum >= 0, quantum * np.round(values / self._safe_quantum), values)",
        ("tests/envs/test_analytic_envs.py::test_native_vector_env_equals_single_envs",),
    ),
    Mutation(
        "Ray workers' results kept in the order they finish",
        "visco_gym/parallel.py",
        "        index = pending.pop(done[0])\n",
        "        pending.pop(done[0])\n        index = results.index(None)\n",
        ("tests/test_parallel.py",),
    ),
    Mutation(
        "embedded Ray joins a cluster running on this machine",
        "visco_gym/parallel.py",
        'ray.init(address=target or "local", **options)',
        "ray.init(address=target, **options)",
        (
            "tests/test_parallel.py::test_embedded_ray_starts_its_own_instance_beside_a_cluster_on_this_machine",
        ),
    ),
    Mutation(
        "one episode's material: the nominal one whatever the episode drew",
        "visco_gym/tasks/base.py",
        "            return materials[int(index)]\n",
        "            return self.material\n",
        ("tests/materials/test_material_lists.py",),
    ),
    Mutation(
        "Regrasp's single blocks drawn on numpy (its int delay becomes a float)",
        "visco_gym/tasks/regrasp.py",
        "    # (not batch_starts: its delay, an int of steps, is a float in a batch)\n",
        "    batch_starts = True\n",
        (
            "tests/envs/test_analytic_envs.py::test_a_single_env_draws_its_episodes_in_doubling_blocks_and_they_are_the_scalar_draws",
        ),
    ),
    Mutation(
        "a block's episodes start from its first episode's state",
        "visco_gym/envs/analytic.py",
        "            return episodes[i], None if starts is None else starts[i]\n",
        "            return episodes[i], None if starts is None else starts[0]\n",
        (
            "tests/envs/test_analytic_envs.py::test_a_single_env_draws_its_episodes_in_doubling_blocks_and_they_are_the_scalar_draws",
        ),
    ),
    Mutation(
        "the scalar maximum: the second of two equal numbers (a signed zero flips)",
        "visco_gym/model/backend.py",
        "    return y if y > x else x\n",
        "    return x if x > y else y\n",
        ("tests/model/test_backends.py",),
    ),
    Mutation(
        "one episode's feasible interval keeps the loosest upper bound",
        "visco_gym/model/backend.py",
        "if (bound := a / -b) < high:",
        "if (bound := a / -b) > high:",
        ("tests/model/test_backends.py",),
    ),
    Mutation(
        "a reset hands out the environment's own observation array",
        "visco_gym/envs/analytic.py",
        '        return self._obs.copy(), {"task": dict(self._params)}\n',
        '        return self._obs, {"task": dict(self._params)}\n',
        ("tests/envs/test_analytic_envs.py::test_the_caller_owns_every_observation_it_is_handed",),
    ),
    Mutation(
        "the sensor reads a true list of any length (cut to the fields silently)",
        "visco_gym/tasks/tactile.py",
        "        if len(true) != len(self._noise):\n",
        "        if False:\n",
        (
            "tests/tasks/test_tactile_preload.py::test_a_reading_of_the_wrong_size_is_an_error_naming_the_fields",
        ),
    ),
)


GOLDEN = "tests/envs/test_golden.py"


def _copy_tree(destination: Path) -> None:
    files = subprocess.run(
        ["git", "ls-files", "-co", "--exclude-standard"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.split()
    for name in files:
        source = ROOT / name
        if source.is_file():
            target = destination / name
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, target)


def run(mutation: Mutation) -> dict:
    """Apply one mutation to a fresh copy and run its tests; what failed and how long it took."""
    with tempfile.TemporaryDirectory() as tmp:
        tree = Path(tmp)
        _copy_tree(tree)
        path = tree / mutation.path
        text = path.read_text()
        if text.count(mutation.old) != 1:
            raise ValueError(
                f"{mutation.name!r}: the code to mutate occurs {text.count(mutation.old)} times "
                f"in {mutation.path} (expected once): the mutation is stale"
            )
        path.write_text(text.replace(mutation.old, mutation.new))
        start = time.perf_counter()
        done = subprocess.run(
            [
                sys.executable,
                "-m",
                "pytest",
                "-q",
                "-rf",
                "--maxfail=3",
                "-p",
                "no:cacheprovider",
                *mutation.tests,
            ],
            cwd=tree,
            env={**os.environ, "PYTHONPATH": str(tree)},
            capture_output=True,
            text=True,
            check=False,
        )
        failed = re.findall(r"^FAILED (\S+)", done.stdout, re.M)
        return {
            "mutation": mutation.name,
            "file": mutation.path,
            "caught": done.returncode != 0,
            "failing": failed,
            "seconds": round(time.perf_counter() - start, 1),
        }


def main(argv=None) -> list[dict]:
    """Run every mutation (or ``--only`` some) and print the table."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--only", nargs="+", help="mutations whose name contains these words")
    parser.add_argument("--json", help="also write the results to this file")
    parser.add_argument(
        "--without-golden",
        action="store_true",
        help="leave out the golden rollouts: is each bug also caught by a physics test?",
    )
    args = parser.parse_args(argv)
    chosen = [m for m in MUTATIONS if not args.only or any(word in m.name for word in args.only)]
    results = []
    for i, mutation in enumerate(chosen, 1):
        print(f"[{i}/{len(chosen)}] {mutation.name}", file=sys.stderr, flush=True)
        if args.without_golden:
            tests = tuple(t for t in mutation.tests if t != GOLDEN)
            mutation = Mutation(mutation.name, mutation.path, mutation.old, mutation.new, tests)
        results.append(run(mutation))
    print("| mutation | file | caught | failing tests (first) | s |")
    print("|---|---|---|---|---|")
    for r in results:
        failing = ", ".join(f"`{t.split('::')[-1]}`" for t in r["failing"][:2]) or "-"
        caught = "yes" if r["caught"] else "**NO**"
        print(f"| {r['mutation']} | `{r['file']}` | {caught} | {failing} | {r['seconds']} |")
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1))
    if not all(r["caught"] for r in results):
        sys.exit(1)
    return results


if __name__ == "__main__":
    main()
