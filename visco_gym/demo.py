"""An episode as an animation: ``visco-gym demo --env ID --out file.gif``.

PyBullet ids are filmed headless (TinyRenderer) every ``interval`` s of simulated time while
they step; analytic ids give one schematic frame per decision. Each frame is captioned with the
simulated time, and the last one with the episode's outcome. For a tactile task the readings
are drawn beside the gripper: fingertip 1's indentation, contact radius, shear and grasp force
against the time since the close, as the sensor gave them up to that frame (so the creep
shows as the indentation and the radius growing while the grasp waits).

The actions are random (seeded), one fixed ``action`` at every step, or a named ``policy``
of the task: a heuristic, ``optimum``, or for a tactile task ``blind`` and
``estimate-then-act``.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import gymnasium as gym
import numpy as np

import visco_gym

from .tasks.rng import check_seed


def _caption(frame: np.ndarray, lines: list[str]) -> np.ndarray:
    from PIL import Image, ImageDraw

    image = Image.fromarray(frame)
    draw = ImageDraw.Draw(image)
    for i, line in enumerate(lines):
        draw.text((6, 4 + 12 * i), line, fill=(20, 20, 20))
    return np.asarray(image)


def _enlarged(frame: np.ndarray) -> np.ndarray:
    """Return a schematic frame (320x240) at the demo's 640x480: each pixel doubled (crisp)."""
    return np.repeat(np.repeat(frame, 2, axis=0), 2, axis=1)


PUSH_COLOUR = (230, 120, 20)


def draw_push(frame: np.ndarray, push: dict, name: str = "perturbation") -> np.ndarray:
    """Return ``frame`` with the push on the object drawn as an arrow labelled ``name`` (a copy).

    ``push``: :meth:`~visco_gym.sim.scene.Scene.push_arrow`'s (the force, N, and the arrow's
    start and end pixels).
    """
    from PIL import Image, ImageDraw

    image = Image.fromarray(frame)
    draw = ImageDraw.Draw(image)
    start, end = np.asarray(push["start"]), np.asarray(push["end"])
    draw.line([tuple(start), tuple(end)], fill=PUSH_COLOUR, width=4)
    along = end - start
    size = float(np.hypot(*along))
    if size > 0:  # the head: two strokes back from the tip at +-30 degrees
        back = -along / size * min(14.0, 0.4 * size)
        for angle in (np.pi / 6, -np.pi / 6):
            c, s = np.cos(angle), np.sin(angle)
            wing = end + np.array([c * back[0] - s * back[1], s * back[0] + c * back[1]])
            draw.line([tuple(end), tuple(wing)], fill=PUSH_COLOUR, width=4)
    label = f"{name} {np.linalg.norm(push['force']):.2f} N"
    # past the tip, on a white box: legible over the object
    corner = end + (along / size * 8.0 if size > 0 else 0.0) + np.array([0.0, -6.0])
    box = draw.textbbox(tuple(corner), label)
    draw.rectangle((box[0] - 2, box[1] - 2, box[2] + 2, box[3] + 2), fill=(255, 255, 255))
    draw.text(tuple(corner), label, fill=PUSH_COLOUR)
    return np.asarray(image)


def _policies(env, seed: int) -> dict:
    """Return the named policies a demo can play: the task's baselines and references."""
    from .policies import baselines

    named = {p.name: p for p in baselines(env, seed)}
    spec = env.unwrapped.task_spec
    if spec.references is not None:
        named.update({p.name: p for p in spec.part("references")(env.unwrapped.task).values()})
    return named


READING_ROWS = (  # quantity, label, unit scale, unit
    ("indentation", "indentation", 1e3, "mm"),
    ("radius", "contact radius", 1e3, "mm"),
    ("shear", "shear in the hand", 1e3, "mm"),
    ("force", "grasp force", 1.0, "N"),
)
PANEL_WIDTH = 200


CONTACT_ROWS = (  # what the contact does, from the recorded trajectory
    ("sag", "in-hand sag", 1e6, "um"),
    ("K_n", "pad 1 normal stiffness K_n", 1.0, "N/m"),
    ("K_t", "pad 1 tangential stiffness K_t", 1.0, "N/m"),
)
PANEL_POINTS = 400  # the most trajectory points a plot draws (the data keep every one)
METRICS_HEIGHT = 64  # px at the contact panel's foot: G1-G3 at the test (metrics_strip)


def contact_series(trajectory: dict) -> list:
    """Return the panel's data of a recorded trajectory: ``(time, {sag, K_n, K_t})`` per sample.

    ``trajectory`` is :meth:`~visco_gym.sim.scene.Scene.trajectory`'s (every physics step and
    fast-forward jump).
    """
    keys = [row[0] for row in CONTACT_ROWS]
    return [
        (float(t), {k: float(trajectory[k][i]) for k in keys})
        for i, t in enumerate(trajectory["time"])
    ]


def metrics_strip(panel: np.ndarray, metrics: dict, reference, tested: str) -> np.ndarray:
    """Return ``panel`` with G1-G3 of the test against the reference grasp's at its foot.

    Each metric over the reference's as a number and a bar (full: twice the reference, a red
    tick at the reference), under the test's verdict ``tested``; a copy, an RGB array.
    """
    from PIL import Image, ImageDraw

    image = Image.fromarray(panel)
    draw = ImageDraw.Draw(image)
    top = panel.shape[0] - METRICS_HEIGHT + 4
    draw.text((8, top), f"at the test: {tested}", fill=(20, 20, 20))
    for i, (key, ref) in enumerate(zip(("G1", "G2", "G3"), reference, strict=True)):
        ratio = metrics[key] / ref
        draw.text((8, top + 14 * (i + 1)), f"{key} / reference {ratio:6.2f}", fill=(20, 20, 20))
        bar = min(max(ratio / 2.0, 0.0), 1.0) * 60  # full bar: twice the reference
        y = top + 14 * (i + 1) + 3
        draw.rectangle((128, y, 128 + bar, y + 7), fill=(80, 80, 80))
        draw.line((158, y - 2, 158, y + 9), fill=(200, 40, 40))  # the reference's level
    return np.asarray(image)


def readings_panel(
    readings: list, shown: int, height: int, fields: dict, rows=READING_ROWS, points=None
) -> np.ndarray:
    """Draw the first ``shown`` readings of an episode as small plots, a row each (RGB array).

    ``readings``: ``(time s, {field: value})`` of every reading of the episode (its axes'
    ranges, the same in every frame); ``fields``: the field drawn per quantity of ``rows``
    (quantity, label, unit scale, unit); ``points``: draw at most this many (evenly picked).
    """
    from PIL import Image, ImageDraw

    image = Image.new("RGB", (PANEL_WIDTH, height), (255, 255, 255))
    draw = ImageDraw.Draw(image)
    times = [t for t, _ in readings]
    t_high = max(max(times, default=1.0), 1e-9)
    row_height = height // len(rows)
    left, right = 8, PANEL_WIDTH - 8
    drawn = range(shown)
    if points is not None and shown > points:
        drawn = np.unique(np.linspace(0, shown - 1, points).round().astype(int)).tolist()
    for i, (quantity, label, scale, unit) in enumerate(rows):
        top = i * row_height
        values = [r[fields[quantity]] * scale for _, r in readings]
        low, high = min(values, default=0.0), max(values, default=1.0)
        if high - low < 1e-12:
            low, high = low - 0.5, high + 0.5
        plot_top, plot_bottom = top + 26, top + row_height - 6
        current = f"{values[shown - 1]:.3f} {unit}" if shown else "-"
        draw.text((left, top + 2), label, fill=(20, 20, 20))
        draw.text((left, top + 13), current, fill=(180, 40, 40))
        draw.rectangle((left, plot_top, right, plot_bottom), outline=(190, 190, 190))

        def point(t, v, low=low, high=high, top=plot_top, bottom=plot_bottom):
            x = left + (right - left) * t / t_high
            return x, bottom - (bottom - top) * (v - low) / (high - low)

        line = [point(times[j], values[j]) for j in drawn]
        if len(line) > 1:
            draw.line(line, fill=(40, 90, 180), width=2)
        if points is None:  # the readings as dots (a trajectory is a line)
            for x, y in line:
                draw.ellipse((x - 2, y - 2, x + 2, y + 2), fill=(40, 90, 180))
    # the time axis, shared by the four plots: since the close
    draw.text((right - 60, 2), f"0 - {t_high:.2f} s", fill=(120, 120, 120))
    return np.asarray(image)


def _write_gif(out: Path, images: list, fps: int) -> None:
    from PIL import Image

    pictures = [Image.fromarray(x) for x in images]
    pictures[0].save(
        out, save_all=True, append_images=pictures[1:], duration=int(1000 / fps), loop=0
    )


def _write_mp4(out: Path, images: list, fps: int) -> None:
    import imageio

    imageio.mimwrite(out, images, fps=fps, macro_block_size=8)


def _writer(out: Path):
    """Return the writer of ``out``'s format, or a ``ValueError`` naming what is wrong.

    A GIF (Pillow), or an MP4 where the ``imageio`` ffmpeg plugin is installed (``pip install
    imageio[ffmpeg]``); the folder must be writable (or creatable in a writable one).
    """
    suffix = out.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"--out must name a .gif or .mp4 file, got {str(out)!r}")
    if suffix == ".mp4":
        try:
            import imageio  # noqa: F401
            import imageio_ffmpeg  # noqa: F401
        except ImportError:
            raise ValueError(
                f"--out {str(out)!r}: an MP4 needs imageio's ffmpeg plugin "
                "(pip install 'imageio[ffmpeg]'); or write a .gif"
            ) from None
    if out.is_dir():
        raise ValueError(f"--out must name a file, got the folder {str(out)!r}")
    folder = out.parent.resolve()
    while not folder.exists():  # the first folder that exists must let us create the rest
        folder = folder.parent
    if not folder.is_dir() or not os.access(folder, os.W_OK):
        raise ValueError(f"--out {str(out)!r}: cannot write in {str(folder)!r}")
    return _write_mp4 if suffix == ".mp4" else _write_gif


def run_demo(
    env_id: str,
    out: str | Path,
    seed: int = 0,
    action=None,
    interval: float = 0.02,
    fps: int = 25,
    max_steps: int = 200,
    progress=None,
    policy: str | None = None,
    full_stepping: bool = False,
) -> dict:
    """Play one episode of ``env_id`` and save it at ``out`` (a GIF, or an MP4: see ``_writer``).

    ``action``: the action taken at every step (a sequence of floats in [-1, 1]); ``policy``:
    the name of one of the task's heuristics or references (``optimum``, for a tactile task
    ``blind`` and ``estimate-then-act``); random actions seeded by ``seed`` when neither.
    ``full_stepping``: a PyBullet id steps its holds at 1 kHz instead of fast-forwarding them
    (``timing.fast_forward: false``), so that frames show the grasp while it creeps. Returns a
    summary: steps, frames, return, the last step's survival and G1-G3, and the path written.
    """
    out = Path(out)
    writer = _writer(out)  # a bad --out stops here, before the episode runs
    if not (isinstance(fps, int) and 1 <= fps <= 100):
        raise ValueError(f"fps must be an integer in [1, 100], got {fps!r}")
    seed = check_seed(seed)
    # (an analytic id draws a frame per decision and does not use it: checked all the same)
    if isinstance(interval, bool) or not (
        isinstance(interval, int | float) and math.isfinite(interval) and interval > 0
    ):
        raise ValueError(f"interval must be a time > 0 s, got {interval!r}")
    if not (isinstance(max_steps, int) and max_steps >= 1):
        raise ValueError(f"max_steps must be a positive integer, got {max_steps!r}")
    if action is not None and policy is not None:
        raise ValueError("give --action or --policy, not both")
    known = sorted(visco_gym.env_ids())
    if env_id not in known:
        raise ValueError(f"--env must be one of {', '.join(known)}; got {env_id!r}")
    task_spec = visco_gym.spec_of(env_id)
    simulated = env_id == task_spec.simulated_id
    if full_stepping and not simulated:
        raise ValueError(f"--full-stepping needs a PyBullet id, got {env_id!r}")
    if not simulated and task_spec.frame is None:
        raise ValueError(f"--env {env_id!r} draws no frames: its task record has no schematic")
    options = {"timing": {"fast_forward": False}} if full_stepping else {}
    env = gym.make(env_id, render_mode="rgb_array", **options)
    sensor = getattr(env.unwrapped.task, "sensor", None)  # a tactile task's
    readings: list = []  # (time, info) of every reading
    try:
        shape = env.action_space.shape
        if action is not None:
            action = np.asarray(action, dtype=np.float32)
            if action.shape != shape:
                raise ValueError(f"--action needs {shape[0]} numbers, got {action.size}")
        player = None
        if policy is not None:
            named = _policies(env, seed)
            if policy not in named:
                raise ValueError(f"--policy must be one of {', '.join(named)}; got {policy!r}")
            player = named[policy]
        rng = np.random.default_rng(seed)
        recorded = env.unwrapped.record(interval, pushes=True) if simulated else None
        contact = simulated and sensor is None  # a panel of what the contact does over time
        if contact:
            env.unwrapped.scene.recording = True
        obs, info = env.reset(seed=seed)
        if player is not None:
            player.reset(env.unwrapped, obs, info)
        if sensor is not None:  # a reading the task takes at the start (Tactile Regrasp's)
            opening = env.unwrapped.task.decode_readings(obs)  # from the observation (float32)
            readings += [(float(r["time"]), r) for r in reversed(opening)]

        # (time, frame, readings known when it was taken, push arrow); the recorder films t = 0
        def shot():  # a frame of the world now, at the demo's size
            return env.render() if simulated else _enlarged(env.render())

        frames = [] if simulated else [(0.0, shot(), len(readings), None)]
        total, steps, info = 0.0, 0, {}
        for steps in range(1, max_steps + 1):
            if player is not None:
                a = player.act(obs)
            elif action is not None:
                a = action
            else:
                a = rng.uniform(-1, 1, shape).astype(np.float32)
            known_readings = len(readings)
            obs, reward, terminated, truncated, info = env.step(a)
            total += reward
            if sensor is not None:
                readings.append((float(info["time"]), info))
            if simulated:
                frames += [(t, f, known_readings, push) for t, f, push in recorded]
                if not recorded:  # a fast-forwarded decision: one frame at its end
                    now = env.unwrapped.scene.sim.time
                    frames.append((now, shot(), len(readings), None))
                recorded.clear()
            else:
                step_time = float(info.get("time_used", steps))
                frames.append((step_time, shot(), len(readings), None))
            if progress is not None:
                progress(steps, len(frames))
            if terminated or truncated:
                break
        frames.append((frames[-1][0], shot(), len(readings), None))
        series = contact_series(env.unwrapped.scene.trajectory()) if contact else []
    finally:
        env.close()
    outcome = "survived" if info.get("survived") else "dropped" if info.get("dropped") else "failed"
    push_name = "perturbation" if sensor is None else "load"  # the tactile tasks' placement
    captions = [[env_id, f"t = {t:6.2f} s"] for t, *_ in frames[:-1]]
    captions.append([env_id, f"{outcome}, return {total:.3f}"])
    images = [
        _caption(f if push is None else draw_push(f, push, push_name), lines)
        for (_, f, _, push), lines in zip(frames, captions, strict=True)
    ]
    if sensor is not None:  # the readings beside the gripper
        fields = {q: next(f for f in sensor.fields if f.startswith(q)) for q, *_ in READING_ROWS}
        images = [
            np.concatenate([image, readings_panel(readings, shown, image.shape[0], fields)], 1)
            for image, (_, _, shown, _) in zip(images, frames, strict=True)
        ]
    elif contact:  # the sag and the pad's stiffness up to each frame's time
        times = np.array([t for t, _ in series])
        fields = {q: q for q, *_ in CONTACT_ROWS}
        images = [
            np.concatenate(
                [
                    image,
                    np.concatenate(
                        [
                            readings_panel(
                                series,
                                int(np.searchsorted(times, t + 1e-9)),
                                image.shape[0] - METRICS_HEIGHT,
                                fields,
                                CONTACT_ROWS,
                                PANEL_POINTS,
                            ),
                            np.full((METRICS_HEIGHT, PANEL_WIDTH, 3), 255, np.uint8),
                        ]
                    ),
                ],
                1,
            )
            for image, (t, *_) in zip(images, frames, strict=True)
        ]
        if all(k in info for k in ("G1", "G2", "G3")):  # the last frame: the test's metrics
            reference = env.unwrapped.task.reference
            images[-1][:, -PANEL_WIDTH:] = metrics_strip(
                images[-1][:, -PANEL_WIDTH:], info, reference, outcome
            )
    out.parent.mkdir(parents=True, exist_ok=True)
    writer(out, images, fps)
    return {
        "env": env_id,
        "seed": seed,
        "steps": steps,
        "frames": len(images),
        "return": float(total),
        "survived": bool(info.get("survived", False)),
        "dropped": bool(info.get("dropped", False)),
        **{k: float(info[k]) for k in ("G1", "G2", "G3") if k in info},
        "readings": len(readings),
        "policy": policy or ("fixed" if action is not None else "random"),
        "path": str(out),
        # the contact panel's data: every sample of the recorded trajectory (not printed)
        "panel": {k: [v[k] for _, v in series] for k in ("sag", "K_n", "K_t")}
        | {"time": [t for t, _ in series]},
    }
