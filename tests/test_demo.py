"""``visco-gym demo``: an episode saved as an animated GIF, headless."""

from __future__ import annotations

import json
import sys
import zlib

import gymnasium as gym
import numpy as np
import pytest
from PIL import Image

from visco_gym import cli

pytestmark = pytest.mark.heavy(100)  # seconds under -n 2: run first (tests/conftest.py)


@pytest.mark.parametrize(
    "env_id, action",
    [
        ("visco_gym/Preload-v0", ["0.5", "0", "0.2"]),
        ("visco_gym/Regrasp-v0", None),
        ("visco_gym/PreloadAnalytic-v0", None),
    ],
)
def test_demo_writes_an_animation_of_the_episode(tmp_path, capsys, env_id, action):
    out = tmp_path / "episode.gif"
    argv = ["demo", "--env", env_id, "--out", str(out), "--seed", "2", "--interval", "0.05"]
    if action:
        argv += ["--action", *action]
    assert cli.main(argv) == 0
    summary = json.loads(capsys.readouterr().out)
    gif = Image.open(out)
    assert gif.n_frames == summary["frames"] >= 3
    first, last = np.asarray(gif.convert("RGB")), None
    gif.seek(gif.n_frames - 1)
    last = np.asarray(gif.convert("RGB"))
    # the schematic's doubled; the camera's and the contact panel beside it
    size = (480, 640) if "Analytic" in env_id else (480, 640 + 200)
    assert first.shape == (*size, 3) and not np.array_equal(first, last)  # something moved


def test_a_tactile_demo_draws_the_readings_beside_the_gripper(tmp_path, capsys):
    """A policy that waits for the creep to settle: the readings' plots grow frame by frame
    beside the gripper, and the last frame shows every reading of the episode."""
    out = tmp_path / "tactile.gif"
    argv = ["demo", "--env", "visco_gym/TactilePreload-v0", "--out", str(out), "--seed", "3"]
    assert cli.main([*argv, "--policy", "creep-settled", "--interval", "0.05"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["policy"] == "creep-settled" and summary["steps"] >= 5
    gif = Image.open(out)
    assert gif.n_frames == summary["frames"] >= summary["steps"]  # a frame per decision at least
    panels = []
    for i in (0, gif.n_frames - 1):
        gif.seek(i)
        frame = np.asarray(gif.convert("RGB"))
        assert frame.shape == (480, 640 + 200, 3)
        panels.append(frame[:, 320:].astype(int))
    # the plots' ink (not white) grows as the readings come
    ink = [int((panel.sum(axis=2) < 600).sum()) for panel in panels]
    assert ink[1] > ink[0] + 500


def _first_panel_ink(tmp_path, capsys, env_id: str) -> tuple[int, dict]:
    out = tmp_path / f"{env_id.split('/')[1]}.gif"
    argv = ["demo", "--env", env_id, "--out", str(out), "--seed", "2", "--policy", "blind"]
    assert cli.main(argv) == 0
    summary = json.loads(capsys.readouterr().out)
    gif = Image.open(out)
    gif.seek(0)
    panel = np.asarray(gif.convert("RGB"))[:, -200:].astype(int)
    return int((panel.sum(axis=2) < 600).sum()), summary


@pytest.mark.parametrize("regrasp_id", ["TactileRegraspAnalytic-v0", "TactileRegrasp-v0"])
def test_the_tactile_regrasp_demo_plots_the_reading_taken_at_the_start(
    tmp_path, capsys, regrasp_id
):
    """Tactile Regrasp reads fingertip 1 when the hand has closed (t = 0, before any step; in
    PyBullet the simulation's reading of the closed grasp): its demo's first frame already
    shows that reading, and every step adds one; Tactile Preload's first reading comes with its
    first step, so its first frame's plots are empty."""
    regrasp_ink, regrasp = _first_panel_ink(tmp_path, capsys, f"visco_gym/{regrasp_id}")
    preload_ink, preload = _first_panel_ink(tmp_path, capsys, "visco_gym/TactilePreloadAnalytic-v0")
    assert regrasp["readings"] == regrasp["steps"] + 1
    assert preload["readings"] == preload["steps"]
    assert regrasp_ink > preload_ink + 20  # the four points (and their labels) drawn at t = 0


@pytest.mark.parametrize(
    "argv, message",
    [
        (["demo", "--env", "visco_gym/Nope-v0", "--out", "x.gif"], "--env must be one of"),
        (["demo", "--out", "x.png"], "--out must name a .gif or .mp4 file, got 'x.png'"),
        (["demo", "--out", "."], "--out must name a .gif or .mp4 file, got '.'"),
        (["demo", "--out", "a.gif/b.gif"], None),  # a file where a folder should be
        (["demo", "--out", "x.gif", "--action", "0.1"], "--action needs 3 numbers, got 1"),
        (["demo", "--out", "x.gif", "--interval", "0"], "interval must be a time > 0 s"),
        (
            [
                "demo",
                "--env",
                "visco_gym/PreloadAnalytic-v0",
                "--out",
                "x.gif",
                "--interval",
                "inf",
            ],
            "interval must be a time > 0 s, got inf",  # unused by an analytic id, still checked
        ),
        (
            ["demo", "--out", "x.gif", "--seed", "-1"],
            "argument --seed: must be an integer in [0, 2**64 - 1], got -1",
        ),
        (["demo", "--out", "x.gif", "--policy", "psychic"], "--policy must be one of random"),
        (
            ["demo", "--out", "x.gif", "--policy", "greedy", "--action", "0", "0", "0"],
            "give --action or --policy, not both",
        ),
    ],
)
def test_demo_bad_input_exits_2_with_message(argv, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a.gif").write_bytes(b"")  # a file, in the way of a folder "a.gif"
    with pytest.raises(SystemExit) as exit_info:
        cli.main(argv)
    assert exit_info.value.code == 2
    message = message or f"cannot write in {str(tmp_path / 'a.gif')!r}"
    assert message in capsys.readouterr().err


def test_a_bad_out_stops_the_demo_before_the_episode(tmp_path, monkeypatch):
    """A folder that cannot be made (a file stands where it should be) or an MP4 without
    imageio's ffmpeg plugin is one clear error before any environment is made (the episode
    never runs)."""
    from visco_gym import demo

    made = []
    monkeypatch.setattr(demo.gym, "make", lambda *a, **k: made.append(a) or None)
    (tmp_path / "runs").write_bytes(b"")
    with pytest.raises(ValueError, match="cannot write in"):
        demo.run_demo("visco_gym/Preload-v0", tmp_path / "runs" / "demo" / "episode.gif")
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # the plugin absent
    with pytest.raises(ValueError, match=r"an MP4 needs imageio's ffmpeg plugin"):
        demo.run_demo("visco_gym/Preload-v0", tmp_path / "episode.mp4")
    assert made == []


def test_an_mp4_gets_the_frames_of_the_gif(tmp_path, monkeypatch, capsys):
    """Where imageio's ffmpeg plugin is installed the same frames go to an MP4 (a stand-in
    imageio here: the machine has none) at the demo's frame rate."""
    import types

    written = {}
    fake = types.ModuleType("imageio")
    fake.mimwrite = lambda path, images, fps, **_: written.update(
        path=path, frames=len(images), shape=images[0].shape, fps=fps
    )
    monkeypatch.setitem(sys.modules, "imageio", fake)
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", types.ModuleType("imageio_ffmpeg"))
    argv = ["demo", "--env", "visco_gym/Regrasp-v0", "--seed", "2", "--interval", "0.05"]
    assert cli.main([*argv, "--out", str(tmp_path / "episode.mp4")]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert written["frames"] == summary["frames"] >= 3 and written["shape"] == (480, 640 + 200, 3)
    assert written["fps"] == 25 and not (tmp_path / "episode.mp4").exists()  # the stand-in


@pytest.mark.parametrize(
    "env_id, action", [("visco_gym/Preload-v0", [0.5, 0.0, 0.2]), ("visco_gym/Regrasp-v0", None)]
)
def test_the_contact_panel_draws_the_recorded_trajectory(tmp_path, env_id, action):
    """The panel beside a PyBullet episode plots every recorded sample of the in-hand sag and
    pad 1's K_n, K_t: the same series as the episode played again without a camera (the world
    is rebuilt at each reset, so the physics does not depend on the frames); the pad creeps
    (K_n falls from its peak once the force is held) and the panel's ink grows frame by
    frame; the last frame adds G1-G3 of the test against the reference grasp's."""
    from visco_gym import demo

    seed = 2
    summary = demo.run_demo(env_id, tmp_path / "episode.gif", seed, action, interval=0.1)
    env = gym.make(env_id)
    env.unwrapped.scene.recording = True
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    while True:
        shape = env.action_space.shape
        a = np.asarray(action, np.float32) if action else rng.uniform(-1, 1, shape)
        a = a.astype(np.float32)
        *_, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            break
    trajectory = env.unwrapped.scene.trajectory()
    env.close()
    for key in ("time", "sag", "K_n", "K_t"):
        assert np.array_equal(summary["panel"][key], trajectory[key]), key
    # the close ramps the force up (K_n ~ F^(1/3) rises), then the held pad creeps: K_n falls
    peak = int(np.argmax(trajectory["K_n"]))
    assert len(trajectory["time"]) > 50 and trajectory["K_n"][-1] < 0.99 * trajectory["K_n"][peak]
    gif = Image.open(tmp_path / "episode.gif")
    ink = []
    for i in (1, gif.n_frames - 1):
        gif.seek(i)
        panel = np.asarray(gif.convert("RGB"))[:, 640:].astype(int)
        ink.append(int((panel.sum(axis=2) < 600).sum()))
    assert gif.size == (640 + 200, 480) and ink[1] > ink[0] + 200
    # G1-G3 of the test against the reference at the panel's foot, in the last frame only
    strips = []
    for i in (0, gif.n_frames - 2, gif.n_frames - 1):
        gif.seek(i)
        strip = np.asarray(gif.convert("RGB"))[-demo.METRICS_HEIGHT :, 640:].astype(int)
        strips.append(int((strip.sum(axis=2) < 600).sum()))
    assert strips[0] == strips[1] == 0 and strips[2] > 100


def _orange_pixels(frame: np.ndarray) -> int:
    from visco_gym.demo import PUSH_COLOUR

    close = np.abs(frame.astype(int) - np.array(PUSH_COLOUR)).max(axis=2) <= 20
    return int(close.sum())


@pytest.mark.parametrize(
    "env_id, action", [("visco_gym/Preload-v0", [0.5, 0.0, 0.2]), ("visco_gym/Regrasp-v0", None)]
)
def test_the_perturbation_is_an_arrow_while_it_acts(tmp_path, env_id, action):
    """Frames every 50 ms: the arrow (and its label, in the arrow's colour) shows in exactly the
    frames filmed while the perturbation pushes (its configured duration over the interval:
    4 for the default 0.2 s), one run of them, and in no other."""
    from visco_gym import demo

    duration = gym.make(env_id).unwrapped.task.config["perturbation"]["duration"]
    assert duration == 0.2
    out = tmp_path / "episode.gif"
    demo.run_demo(env_id, out, 2, action, interval=0.05)
    gif = Image.open(out)
    arrows = []
    for i in range(gif.n_frames):
        gif.seek(i)
        arrows.append(_orange_pixels(np.asarray(gif.convert("RGB"))[:, :640]) > 100)
    shown = np.flatnonzero(arrows)
    assert len(shown) == round(duration / 0.05), shown
    assert np.all(np.diff(shown) == 1) and shown[0] > 0


def _all_ids():
    import visco_gym

    return sorted(env_id for spec in visco_gym.BUILTIN for env_id in spec.env_ids)


@pytest.mark.parametrize("env_id", _all_ids())
@pytest.mark.parametrize("case", ["random", "edge"])
def test_the_demo_runs_headless_for_every_id_seed_and_action(tmp_path, env_id, case):
    """Every registered id, a seed drawn at random and either a random action or one at the
    corners of the action box (every component -1 or +1): the demo finishes its episode and
    writes an animation of 640 x 480 frames (the camera's or the doubled schematic, a panel
    beside it where the task has one) that lasts the summary's frames at 25 fps."""
    from visco_gym import demo

    rng = np.random.default_rng(zlib.crc32(f"{env_id} {case}".encode()))
    seed = int(rng.integers(0, 2**31))
    shape = gym.make(env_id).action_space.shape
    if case == "random":
        action = rng.uniform(-1, 1, shape).tolist()
    else:
        action = rng.choice([-1.0, 1.0], shape).tolist()
    out = tmp_path / "episode.gif"
    summary = demo.run_demo(env_id, out, seed, action, interval=0.1, max_steps=200)
    assert summary["steps"] >= 1 and np.isfinite(summary["return"])
    with Image.open(out) as gif:
        # Pillow merges identical consecutive frames, adding up their durations (25 fps)
        durations = []
        for i in range(gif.n_frames):
            gif.seek(i)
            durations.append(gif.info["duration"])
        assert sum(durations) == 40 * summary["frames"] and summary["frames"] >= 2
        assert gif.size[1] == 480 and gif.size[0] in (640, 640 + demo.PANEL_WIDTH)
