"""Behaviour unchanged: every id replays its golden rollouts (recorded before issue 9's refactor).

For the analytic ids, flags exactly and every number (observations, rewards, every numeric info
entry) to 1e-12, relative and absolute; within 1e-9 for PyBullet; the data come from
:mod:`tests.envs.golden`.

Why not bitwise: the recording machine and a CI machine may differ in CPU, and numpy's SIMD
ufuncs (``exp``, ``log``, ``cbrt``, ...) and OpenBLAS/LAPACK (the reference grasp's metrics)
dispatch per CPU, so the same code gives results a few ulp apart. Measured on 2026-12-17, an
AMD EPYC (numpy dispatch X86_V3, no AVX-512) against the recording: 743 numbers differ, all in
the Preload metric term and rewards and one Regrasp vector reward, by at most 128 ulp (1.7e-14
relative, from cancellation in ``metric - costs``); everything else bitwise. 1e-12 is two orders
above that noise and far below any change of the physics or the logic (which moves numbers by
more than 1e-9).
"""

from __future__ import annotations

import math

import pytest

from . import golden

DATA = golden.load()


def _same(a, b, tol: float, where: str) -> None:
    if isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _same(x, y, tol, f"{where}[{i}]")
        return
    if isinstance(a, str) or isinstance(b, str):  # infinities
        assert a == b, where
        return
    if tol == 0:
        assert a == b or (math.isnan(a) and math.isnan(b)), f"{where}: {a!r} != {b!r}"
    else:
        assert math.isclose(a, b, rel_tol=tol, abs_tol=tol), f"{where}: {a!r} != {b!r}"


def _compare(new: dict, old: dict, tol: float, where: str) -> None:
    _same(new["reset_obs"], old["reset_obs"], tol, f"{where} reset obs")
    assert set(old["task"]) <= set(new["task"]), where
    for key, value in old["task"].items():
        _same(new["task"][key], value, tol, f"{where} task[{key}]")
    assert len(new["steps"]) == len(old["steps"]), f"{where}: episode length"
    for k, (a, b) in enumerate(zip(new["steps"], old["steps"], strict=True)):
        at = f"{where} step {k}"
        assert (a["terminated"], a["truncated"]) == (b["terminated"], b["truncated"]), at
        _same(a["obs"], b["obs"], tol, f"{at} obs")
        _same(a["reward"], b["reward"], tol, f"{at} reward")
        assert set(b["info"]) <= set(a["info"]), (
            f"{at}: info keys {set(b['info']) - set(a['info'])}"
        )
        for key, value in b["info"].items():
            _same(a["info"][key], value, tol, f"{at} info[{key}]")


ANALYTIC_TOL = 1e-12  # a few ulp of CPU-dependent ufuncs, see the module docstring


@pytest.mark.parametrize("env_id", golden.ANALYTIC)
def test_analytic_rollouts_are_unchanged(env_id):
    for seed, old in zip(golden.SEEDS, DATA["episodes"][env_id], strict=True):
        _compare(golden.rollout(env_id, seed), old, ANALYTIC_TOL, f"{env_id} seed {seed}")


@pytest.mark.parametrize("env_id", golden.ANALYTIC)
def test_native_vector_rollouts_are_unchanged(env_id):
    new, old = golden.vector_rollout(env_id), DATA["vector"][env_id]
    for key in ("obs", "reward", "terminated"):
        _same(new[key], old[key], ANALYTIC_TOL, f"{env_id} vector {key}")


@pytest.mark.parametrize("env_id", golden.SIMULATED)
def test_pybullet_rollouts_are_unchanged_within_1e_9(env_id):
    for seed, old in zip(golden.SEEDS, DATA["episodes"][env_id], strict=True):
        _compare(golden.rollout(env_id, seed), old, 1e-9, f"{env_id} seed {seed}")
