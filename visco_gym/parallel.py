"""Jobs shared by worker processes: on Ray when it is installed, else a local process pool.

:func:`map_jobs` runs ``fn(job)`` for every job and returns the results in the jobs' order, so
what a caller builds from them does not depend on how many workers played or where. With Ray
(``pip install -e ".[scale]"``) the jobs are Ray tasks of one CPU each, at most ``workers`` in
flight: without an address on Ray embedded in this process (started with the machine's
cores, stopped at exit), with ``address`` (or ``RAY_ADDRESS``) on a running cluster
(``ray start --head`` and ``ray start --address``, docs/scale.md). Without Ray the jobs go to
a ``concurrent.futures`` process pool of ``workers`` processes on this machine.

Ray is imported only here and only when asked for, so the core install stays light.
"""

from __future__ import annotations

import logging
import os
import socket
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor

SCALE_EXTRA = 'pip install -e ".[scale]"'


def ray_installed() -> bool:
    """Return whether Ray can be imported (the ``scale`` extra)."""
    try:
        import ray  # noqa: F401
    except ImportError:
        return False
    return True


def require_ray(what: str):
    """Return the ``ray`` module, or a RuntimeError naming ``what`` needs the scale extra."""
    try:
        import ray
    except ImportError:
        raise RuntimeError(f"{what} needs Ray: {SCALE_EXTRA}") from None
    return ray


def init_ray(address: str | None = None):
    """Connect to Ray once per process and return the module.

    ``address`` (or the ``RAY_ADDRESS`` environment variable): a running cluster's, e.g.
    ``"192.168.0.10:6379"`` or ``"auto"``; None starts Ray embedded in this process with the
    machine's cores, a new instance even where a cluster runs on this machine (a cluster of
    ``ray start`` is not joined unasked; ``"auto"`` joins it). Quiet: no dashboard, no
    usage-stats notice, the workers' output kept in Ray's log files rather than this
    process's console (a library does not print). An unreachable address is a RuntimeError
    naming it.
    """
    ray = require_ray("--address" if address else "Ray workers")
    if ray.is_initialized():
        return ray
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    target = address or os.environ.get("RAY_ADDRESS") or None
    if target is not None:
        check_address(target)
    options = {
        "include_dashboard": False,
        "log_to_driver": False,
        "logging_level": logging.ERROR,
        "configure_logging": True,
    }
    if target is None:
        options["num_cpus"] = os.cpu_count()
        failure = "Ray could not start embedded in this process"
    else:
        failure = f"--address: no Ray cluster reachable at {target!r}"
    try:
        # "local": a new instance of this process's own, even where a cluster runs on this
        # machine (ray start, a test cluster): without an address Ray would join the cluster
        # it started last and refuse num_cpus
        ray.init(address=target or "local", **options)
    except (ConnectionError, ValueError, RuntimeError) as exc:
        raise RuntimeError(f"{failure}: {exc}") from None
    return ray


def check_address(address: str, timeout: float = 3.0) -> None:
    """Check that a Ray head answers at ``host:port`` (Ray itself would wait minutes).

    ``"auto"`` (the cluster started on this machine) and ``ray://`` client addresses are left
    to Ray. A malformed address is a ValueError, one that does not answer a RuntimeError.
    """
    if address == "auto" or address.startswith("ray://"):
        return
    host, _, port = address.rpartition(":")
    if not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise ValueError(f"--address: expected host:port (or 'auto'), got {address!r}")
    try:
        socket.create_connection((host, int(port)), timeout=timeout).close()
    except OSError as exc:
        raise RuntimeError(
            f"--address: no Ray cluster answers at {address!r} ({exc.strerror or exc}); start "
            "one with ray start --head"
        ) from None


def check_workers(workers) -> int:
    """Return ``workers`` if it is a positive integer, else a ValueError naming it."""
    if not (isinstance(workers, int) and not isinstance(workers, bool) and workers >= 1):
        raise ValueError(f"--workers must be a positive integer, got {workers!r}")
    return workers


def map_jobs(
    fn: Callable,
    jobs: Sequence,
    workers: int = 1,
    address: str | None = None,
    progress: Callable | None = None,
) -> list:
    """Return ``[fn(job) for job in jobs]``, computed by ``workers`` workers.

    Parameters
    ----------
    fn : callable
        A module-level function (it pickles by reference to a worker).
    jobs : sequence
        Picklable arguments, one per call.
    workers : int
        Calls in flight at once; 1 (and no address) runs them here, in order.
    address : str, optional
        A Ray cluster's address: the jobs run there (an error without Ray installed).
    progress : callable, optional
        ``progress(result)`` as each call finishes (in the order they finish).

    Returns
    -------
    list
        The results, in the jobs' order whatever finished first.
    """
    check_workers(workers)
    jobs = list(jobs)
    if workers == 1 and address is None:
        results = []
        for job in jobs:
            results.append(fn(job))
            if progress is not None:
                progress(results[-1])
        return results
    if address is None and not os.environ.get("RAY_ADDRESS") and not ray_installed():
        with ProcessPoolExecutor(workers) as pool:
            results = []
            for result in pool.map(fn, jobs):
                results.append(result)
                if progress is not None:
                    progress(result)
            return results
    return _map_on_ray(fn, jobs, workers, address, progress)


def _map_on_ray(fn, jobs: list, workers: int, address, progress) -> list:
    ray = init_ray(address)
    remote = ray.remote(num_cpus=1, max_retries=0)(fn)
    results: list = [None] * len(jobs)
    pending: dict = {}
    queue = iter(enumerate(jobs))
    for index, job in queue:  # the first ``workers`` jobs
        pending[remote.remote(job)] = index
        if len(pending) == workers:
            break
    while pending:
        done, _ = ray.wait(list(pending), num_returns=1)
        index = pending.pop(done[0])
        try:
            results[index] = ray.get(done[0])
        except ray.exceptions.RayTaskError as exc:  # the job's own exception, re-raised here
            raise exc.as_instanceof_cause() from None
        if progress is not None:
            progress(results[index])
        following = next(queue, None)
        if following is not None:
            pending[remote.remote(following[1])] = following[0]
    return results
