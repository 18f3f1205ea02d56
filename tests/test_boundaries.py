"""The package's boundaries: PyBullet behind one folder, and a library that does not print."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "visco_gym"
BACKEND = PACKAGE / "sim" / "pybullet"
IMPORT = re.compile(
    r"^\s*(import\s+pybullet|from\s+pybullet(_utils)?[\s.]|import\s+pybullet_utils)"
)


def _sources():
    return sorted(p for p in PACKAGE.rglob("*.py") if BACKEND not in p.parents)


def test_no_pybullet_import_outside_the_backend_folder():
    offenders = [
        f"{path.relative_to(PACKAGE)}:{number}"
        for path in _sources()
        for number, line in enumerate(path.read_text().splitlines(), 1)
        if IMPORT.match(line)
    ]
    assert len(_sources()) > 30  # the scan sees the package
    assert offenders == []


def test_the_scan_would_see_an_import():
    assert IMPORT.match("import pybullet") and IMPORT.match("    from pybullet_utils import x")
    assert IMPORT.match("from pybullet import GUI") and not IMPORT.match("# import pybullet")


def test_no_private_pybullet_client_attribute_outside_the_backend_folder():
    offenders = [str(p.relative_to(PACKAGE)) for p in _sources() if "._client" in p.read_text()]
    assert offenders == []


SCRIPT = """
import logging, gymnasium as gym, numpy as np, visco_gym
for env_id in ("visco_gym/Preload-v0", "visco_gym/Regrasp-v0", "visco_gym/PreloadAnalytic-v0"):
    env = gym.make(env_id, render_mode="rgb_array")
    env.reset(seed=0)
    env.render()
    env.step(np.zeros(env.action_space.shape, dtype=np.float32))
    env.close()
"""


def test_creating_and_stepping_every_kind_of_environment_prints_nothing():
    """PyBullet's banners (build time on import, argv[0]= on connect) do not reach the streams."""
    done = subprocess.run(
        [sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=300, check=False
    )
    assert done.returncode == 0, done.stderr
    assert (done.stdout, done.stderr) == ("", "")


def test_pybullet_output_reaches_the_logger_instead():
    script = (
        "import logging; logging.basicConfig(level=logging.DEBUG, format='%(name)s|%(message)s')\n"
        "from visco_gym.sim.pybullet import Simulator\nSimulator().close()\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120, check=False
    )
    assert done.returncode == 0, done.stderr
    assert "visco_gym.sim.pybullet|pybullet: pybullet build time" in done.stderr
    assert "visco_gym.sim.pybullet|pybullet: argv[0]=" in done.stderr
    assert done.stdout == ""
