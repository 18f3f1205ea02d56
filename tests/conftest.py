"""Test configuration for the 2-core CI machine: one thread per worker, a hypothesis profile."""

import os
import sys

# Two pytest workers on two cores: a BLAS or OpenMP pool per worker would spin beside the other
# worker's process (measured: an idle OpenBLAS thread added 12 % CPU to a PyBullet episode).
# Set before numpy loads (nothing imports it before this file); subprocesses inherit it.
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import pytest  # noqa: E402  (after the threads are set)
from hypothesis import HealthCheck, settings  # noqa: E402

settings.register_profile(
    "default", max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile("thorough", max_examples=1000, deadline=None)
settings.load_profile("default")


def pytest_collection_modifyitems(config, items):
    """Run the longest work units first (``pytest.mark.heavy(seconds)``), the rest in order.

    The README's command distributes work units (a module, or a class) over two workers
    (``--dist loadscope --no-loadscope-reorder``); started last, a unit of several minutes
    would leave one worker idle meanwhile. The seconds are measured durations (setup and
    calls under ``-n 2``), only an order: no test reads them.
    """

    def seconds(item):
        marker = item.get_closest_marker("heavy")
        return marker.args[0] if marker else 0.0

    items.sort(key=lambda item: -seconds(item))  # stable: a unit's tests stay together


@pytest.fixture(autouse=True, scope="module")
def _embedded_ray_stopped_after_its_module():
    """Shut down an embedded Ray that a module's tests started (``visco_gym.parallel.init_ray``
    connects once per process and keeps it): idle, its processes took ~8 % of a core
    (measured) from both workers for the rest of the session. A later module starts its own."""
    yield
    ray = sys.modules.get("ray")
    if ray is not None and ray.is_initialized():
        ray.shutdown()
