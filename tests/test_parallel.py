"""visco_gym.parallel: jobs on Ray workers or local processes, results in the jobs' order."""

from __future__ import annotations

import os
import time

import pytest

from visco_gym import parallel


def _square_and_process(x: int) -> tuple[int, int]:
    if x % 2 == 0:  # the even jobs finish after the odd ones submitted after them
        time.sleep(0.05)
    return x * x, os.getpid()


@pytest.mark.parametrize("ray", [True, False], ids=["ray", "process pool"])
def test_jobs_come_back_in_order_from_other_processes(monkeypatch, ray):
    if not ray:  # the core install without the scale extra: a local process pool
        monkeypatch.setattr(parallel, "ray_installed", lambda: False)
    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    finished = []
    results = parallel.map_jobs(_square_and_process, range(12), 2, progress=finished.append)
    assert [value for value, _ in results] == [x * x for x in range(12)]
    assert os.getpid() not in {pid for _, pid in results}  # played by workers
    assert sorted(finished) == sorted(results)  # progress once per job


def test_one_worker_plays_here_in_order():
    finished = []
    results = parallel.map_jobs(_square_and_process, [3, 1, 2], 1, progress=finished.append)
    assert results == finished == [(9, os.getpid()), (1, os.getpid()), (4, os.getpid())]


@pytest.mark.parametrize("workers", [0, -1, 1.5, True, "2"])
def test_bad_workers_is_an_error_naming_them(workers):
    with pytest.raises(ValueError, match=r"--workers must be a positive integer, got "):
        parallel.map_jobs(_square_and_process, [1], workers)


def test_a_bad_or_silent_address_is_an_error_before_ray_waits():
    with pytest.raises(ValueError, match="--address: expected host:port"):
        parallel.check_address("headnode")
    with pytest.raises(RuntimeError, match=r"no Ray cluster answers at '127\.0\.0\.1:1'"):
        parallel.check_address("127.0.0.1:1", timeout=1.0)
    parallel.check_address("auto")  # Ray's own lookup of the local cluster


def test_without_ray_a_sweep_and_an_address_name_the_scale_extra(monkeypatch, tmp_path, capsys):
    import sys

    from visco_gym.cli import main

    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` fails, as without the extra
    assert not parallel.ray_installed()
    with pytest.raises(RuntimeError, match=r'--address needs Ray: pip install -e "\.\[scale\]"'):
        parallel.map_jobs(_square_and_process, [1], 1, address="127.0.0.1:6379")
    config = tmp_path / "sweep.yaml"
    config.write_text("agent: missing.yaml\n")
    with pytest.raises(SystemExit) as exit_info:
        main(["sweep", "--config", str(config)])
    assert exit_info.value.code == 2
    assert 'visco-gym sweep needs Ray: pip install -e ".[scale]"' in capsys.readouterr().err


_EMBEDDED = """
import json, ray
from visco_gym import parallel
results = parallel.map_jobs(json.dumps, [1, 2, 3], 2)  # a function importable by workers
print(json.dumps({"results": results, "cpus": ray.cluster_resources().get("CPU"),
                  "gcs": ray.get_runtime_context().gcs_address}))
"""


def test_embedded_ray_starts_its_own_instance_beside_a_cluster_on_this_machine():
    """Without an address Ray would join the cluster started last on this machine (here a
    one-CPU test cluster) and refuse the embedded instance's num_cpus; the jobs run on an
    instance of the process's own, with the machine's cores."""
    import json
    import subprocess
    import sys

    from ray.cluster_utils import Cluster

    cluster = Cluster(
        initialize_head=True, head_node_args={"num_cpus": 1, "include_dashboard": False}
    )
    try:
        env = {k: v for k, v in os.environ.items() if k != "RAY_ADDRESS"}
        done = subprocess.run(
            [sys.executable, "-c", _EMBEDDED],
            capture_output=True,
            text=True,
            env=env,
            timeout=120,
        )
    finally:
        cluster.shutdown()
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout.strip().splitlines()[-1])
    assert out["results"] == ["1", "2", "3"]
    assert out["cpus"] == os.cpu_count()
    assert out["gcs"] != cluster.address
