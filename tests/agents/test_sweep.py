"""`visco-gym sweep` on Ray Tune: a real two-node cluster, embedded Ray, failures, resuming.

Every sweep runs as the command a user types (a subprocess: its own Ray, its own exit status),
with PPO on the Preload twin for a thousand or two steps per trial.
"""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

pytestmark = pytest.mark.heavy(280)  # seconds under -n 2: run first (tests/conftest.py)

ROOT = Path(__file__).resolve().parents[2]
AGENT = ROOT / "configs" / "agents" / "ppo_preload.yaml"
SHORT = {  # a few thousand steps of PPO, an evaluation every 512 (8 tasks)
    "timesteps": 1024,
    "n_envs": 4,
    "evaluation.every": 512,
    "evaluation.episodes": 8,
    "hyperparameters.n_steps": 64,
    "hyperparameters.batch_size": 64,
    "hyperparameters.n_epochs": 2,
}


def _sweep_file(tmp_path: Path, name: str = "sweep", **changes) -> Path:
    sweep = {
        "agent": str(AGENT),
        "overrides": dict(SHORT),
        "space": {"hyperparameters.learning_rate": {"choice": [1.0e-3, 3.0e-4]}},
        "seeds": [0, 1],
        "metric": "gap",
        "search": {"algorithm": "grid"},
        "scheduler": {"name": "fifo", "grace_period": 256},
    }
    sweep.update(changes)
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(sweep))
    return path


def _command(*args: str, address: str | None = None) -> list[str]:
    command = [sys.executable, "-m", "visco_gym.cli", "sweep", *args]
    return command + (["--address", address] if address else [])


def _environment() -> dict:
    env = dict(os.environ)
    env.pop("RAY_ADDRESS", None)  # embedded unless the test names a cluster
    return env


def _sweep(*args: str, address: str | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        _command(*args, address=address),
        capture_output=True,
        text=True,
        env=_environment(),
        timeout=300,
    )


def _trials(out: Path) -> list[dict]:
    with (out / "trials.csv").open() as handle:
        return list(csv.DictReader(handle))


def test_a_sweep_on_a_two_node_cluster_equals_the_embedded_one_and_its_best_config_trains(
    tmp_path,
):
    """Four trials through --address on Ray's own two-node test cluster (one CPU each): the
    trials run on both nodes; the same sweep without an address (embedded Ray) gives the same
    metrics trial by trial (each trial is seeded training on one torch thread); best.yaml is a
    config `visco-gym train` takes."""
    from ray.cluster_utils import Cluster

    config = _sweep_file(tmp_path)
    cluster = Cluster(
        initialize_head=True, head_node_args={"num_cpus": 1, "include_dashboard": False}
    )
    try:
        worker = cluster.add_node(num_cpus=1)
        nodes = {cluster.head_node.node_id, worker.node_id}
        done = _sweep(
            "--config", str(config), "--out", str(tmp_path / "cluster"), address=cluster.address
        )
    finally:
        cluster.shutdown()
    assert done.returncode == 0, done.stderr
    on_cluster = _trials(tmp_path / "cluster")
    assert [row["status"] for row in on_cluster] == ["completed"] * 4
    assert {row["node"] for row in on_cluster} == nodes  # both nodes ran trials
    assert sorted((row["hyperparameters.learning_rate"], row["seed"]) for row in on_cluster) == [
        ("0.0003", "0"),
        ("0.0003", "1"),
        ("0.001", "0"),
        ("0.001", "1"),
    ]
    assert all(int(row["timesteps"]) == 1024 for row in on_cluster)

    done = _sweep("--config", str(config), "--out", str(tmp_path / "local"))
    assert done.returncode == 0, done.stderr
    local = _trials(tmp_path / "local")
    assert [row["status"] for row in local] == ["completed"] * 4
    assert len({row["node"] for row in local}) == 1
    key = lambda row: (row["hyperparameters.learning_rate"], row["seed"])  # noqa: E731
    assert {key(r): r["gap"] for r in local} == {key(r): r["gap"] for r in on_cluster}

    # the best values by the mean gap over both seeds, recomputed from the rows
    means = {}
    for row in local:
        means.setdefault(row["hyperparameters.learning_rate"], []).append(float(row["gap"]))
    best_rate = min(means, key=lambda rate: sum(means[rate]) / 2)
    summary = json.loads(done.stdout)
    assert summary["best"]["values"] == {"hyperparameters.learning_rate": float(best_rate)}
    assert summary["trials"] == {"completed": 4}
    best = yaml.safe_load((tmp_path / "local" / "best.yaml").read_text())
    assert best["hyperparameters"]["learning_rate"] == float(best_rate)
    assert best["hyperparameters"]["n_epochs"] == 2  # the base's other hyperparameters kept
    assert (tmp_path / "local" / "sweep.png").stat().st_size > 0
    trained = subprocess.run(
        [
            sys.executable,
            "-m",
            "visco_gym.cli",
            "train",
            "--config",
            str(tmp_path / "local" / "best.yaml"),
            "--seed",
            "0",
            "--out",
            str(tmp_path / "best"),
            "--quiet",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert trained.returncode == 0, trained.stderr
    assert json.loads(trained.stdout)["timesteps"] == 1024


def test_a_failing_trial_is_reported_with_its_error_and_the_others_complete(tmp_path):
    """A learning rate of -1 sampled on purpose: torch refuses it in that trial only."""
    config = _sweep_file(
        tmp_path,
        space={"hyperparameters.learning_rate": {"choice": [1.0e-3, -1.0]}},
        seeds=[0],
    )
    done = _sweep("--config", str(config), "--out", str(tmp_path / "out"))
    assert done.returncode == 0, done.stderr
    rows = {row["hyperparameters.learning_rate"]: row for row in _trials(tmp_path / "out")}
    assert rows["0.001"]["status"] == "completed" and rows["0.001"]["error"] == ""
    assert rows["-1.0"]["status"] == "failed"
    assert rows["-1.0"]["error"] == "ValueError: Invalid learning rate: -1.0"
    assert "failed: ValueError: Invalid learning rate: -1.0" in done.stderr
    assert "Traceback" not in done.stderr  # one line per failure; error.txt keeps the rest
    assert json.loads(done.stdout)["trials"] == {"completed": 1, "failed": 1}


def test_optuna_samples_the_space_and_asha_stops_trials_behind(tmp_path):
    """Optuna's TPE (seeded) over a log-uniform learning rate, ASHA from 512 steps on, three
    trials one at a time: every sampled rate inside the range, every trial completed or
    stopped at the rung, the best the completed trial's."""
    config = _sweep_file(
        tmp_path,
        space={"hyperparameters.learning_rate": {"loguniform": [1.0e-4, 3.0e-3]}},
        seeds=[0],
        metric="mean_reward",
        search={"algorithm": "optuna", "trials": 3, "seed": 0},
        scheduler={"name": "asha", "grace_period": 512, "reduction_factor": 2},
        resources={"max_concurrent": 1},
    )
    done = _sweep("--config", str(config), "--out", str(tmp_path / "out"))
    assert done.returncode == 0, done.stderr
    assert "study created" not in done.stderr  # Optuna's log quiet
    rows = _trials(tmp_path / "out")
    rates = [float(row["hyperparameters.learning_rate"]) for row in rows]
    assert len(rows) == 3 and len(set(rates)) == 3
    assert all(1.0e-4 <= rate <= 3.0e-3 for rate in rates)
    for row in rows:
        steps = int(row["timesteps"])
        assert (row["status"], steps) in {("completed", 1024), ("stopped early", 512)}
    best = json.loads(done.stdout)["best"]
    completed = [r for r in rows if r["status"] == "completed"]
    top = max(completed, key=lambda r: float(r["mean_reward"]))
    assert best["values"] == {
        "hyperparameters.learning_rate": float(top["hyperparameters.learning_rate"])
    }


def _finished(out: Path) -> list[Path]:
    """The trials whose last result has every step (the trial's final report)."""
    found = []
    for path in out.glob("tune/trial_*/result.json"):
        lines = path.read_text().splitlines()
        if lines and json.loads(lines[-1]).get("timesteps") == 1024:
            found.append(path)
    return found


def test_an_interrupted_sweep_resumes_with_every_finished_trial_kept(tmp_path):
    """Ctrl-C after the first trial finished (one trial at a time): exit 130 with the resume
    command; --resume completes the three trials, the finished ones' results untouched."""
    config = _sweep_file(
        tmp_path,
        space={"hyperparameters.learning_rate": {"choice": [1.0e-3, 3.0e-4, 1.0e-4]}},
        seeds=[0],
        resources={"max_concurrent": 1},
    )
    out = tmp_path / "out"
    process = subprocess.Popen(
        _command("--config", str(config), "--out", str(out)),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=_environment(),
    )
    deadline = time.monotonic() + 240
    while not _finished(out) and time.monotonic() < deadline and process.poll() is None:
        time.sleep(0.5)
    assert process.poll() is None, "the sweep ended before it could be interrupted"
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=120)
    assert process.returncode == 130, stderr
    assert "--resume" in stderr
    finished = {path: path.read_bytes() for path in _finished(out)}
    assert 1 <= len(finished) < 3

    done = _sweep("--config", str(config), "--out", str(out), "--resume")
    assert done.returncode == 0, done.stderr
    rows = _trials(out)
    assert [row["status"] for row in rows] == ["completed"] * 3
    assert all(int(row["timesteps"]) == 1024 for row in rows)
    for path, content in finished.items():  # kept as they were, not trained again
        assert path.read_bytes() == content


BAD = [
    ({"spaec": {}}, "unknown config key 'spaec'"),
    ({"space": {}}, "config key 'space': the search space is empty"),
    ({"metric": "success_rate"}, "config key 'metric': must be one of ['mean_reward', 'gap']"),
    (
        {"space": {"hyperparameters.learnin_rate": {"choice": [1e-3]}}},
        "'hyperparameters.learnin_rate': not an argument of PPO",
    ),
    (
        {"space": {"hyperparameters.learning_rate": {"loguniform": [1e-4, 1e-3]}}},
        "a grid search takes choice lists only",
    ),
    (
        {"search": {"algorithm": "optuna"}},
        "config key 'seeds': Optuna compares trials on one seed",
    ),
    (
        {
            "space": {"hyperparameters.learning_rate": {"uniform": [1e-3, 1e-4]}},
            "seeds": [0],
            "search": {"algorithm": "optuna"},
        },
        "uniform needs [low, high] with low < high",
    ),
    ({"agent": "missing.yaml"}, "config key 'agent': no agent config at"),
    ({"scheduler": {"name": "asha", "grace_period": 5000}}, "exceeds the trials' timesteps 1024"),
]


@pytest.mark.parametrize(("change", "message"), BAD)
def test_a_bad_sweep_config_stops_with_one_message_before_ray_starts(
    tmp_path, monkeypatch, capsys, change, message
):
    from agents import sweep
    from visco_gym.cli import main

    def no_ray(address=None):
        raise AssertionError("Ray started for a bad sweep config")

    monkeypatch.setattr(sweep, "init_ray", no_ray)
    config = _sweep_file(tmp_path, **change)
    with pytest.raises(SystemExit) as exit_info:
        main(["sweep", "--config", str(config), "--out", str(tmp_path / "out")])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 2  # the banner, the message
    assert not (tmp_path / "out").exists()


def test_resume_without_a_sweep_and_a_sweep_over_another_are_errors(tmp_path, monkeypatch):
    from agents import sweep

    monkeypatch.setattr(sweep, "init_ray", lambda address=None: pytest.fail("Ray started"))
    config = _sweep_file(tmp_path)
    with pytest.raises(ValueError, match="--resume: no sweep in"):
        sweep.run(config, out=tmp_path / "out", resume=True)
    (tmp_path / "out" / "tune").mkdir(parents=True)
    with pytest.raises(ValueError, match="already holds a sweep; use --resume"):
        sweep.run(config, out=tmp_path / "out")
    with pytest.raises(ValueError, match="--trials must be a positive integer, got 0"):
        sweep.run(config, out=tmp_path / "other", trials=0)
