"""An episode as an animation: ``visco-gym demo --env ID --out file.gif``.

PyBullet ids are filmed headless (TinyRenderer) every ``interval`` s of simulated time while
they step; analytic ids give one schematic frame per decision. Each frame is captioned with the
simulated time, and the last one with the episode's outcome.
"""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np

import visco_gym


def _caption(frame: np.ndarray, lines: list[str]) -> np.ndarray:
    from PIL import Image, ImageDraw

    image = Image.fromarray(frame)
    draw = ImageDraw.Draw(image)
    for i, line in enumerate(lines):
        draw.text((6, 4 + 12 * i), line, fill=(20, 20, 20))
    return np.asarray(image)


def run_demo(
    env_id: str,
    out: str | Path,
    seed: int = 0,
    action=None,
    interval: float = 0.02,
    fps: int = 25,
    max_steps: int = 200,
    progress=None,
) -> dict:
    """Play one episode of ``env_id`` and save it as a GIF at ``out``.

    ``action``: the action taken at every step (a sequence of floats in [-1, 1]); random
    actions seeded by ``seed`` when None. Returns a summary: steps, frames, return, the last
    step's survival and G1-G3, and the path written.
    """
    out = Path(out)
    if out.suffix.lower() != ".gif":
        raise ValueError(f"--out must name a .gif file, got {str(out)!r}")
    if not (isinstance(fps, int) and 1 <= fps <= 100):
        raise ValueError(f"fps must be an integer in [1, 100], got {fps!r}")
    if not (isinstance(max_steps, int) and max_steps >= 1):
        raise ValueError(f"max_steps must be a positive integer, got {max_steps!r}")
    known = sorted(visco_gym.env_ids())
    if env_id not in known:
        raise ValueError(f"--env must be one of {', '.join(known)}; got {env_id!r}")
    env = gym.make(env_id, render_mode="rgb_array")
    try:
        shape = env.action_space.shape
        if action is not None:
            action = np.asarray(action, dtype=np.float32)
            if action.shape != shape:
                raise ValueError(f"--action needs {shape[0]} numbers, got {action.size}")
        rng = np.random.default_rng(seed)
        simulated = env.unwrapped.simulated
        recorded = env.unwrapped.record(interval) if simulated else None
        env.reset(seed=seed)
        frames = [] if simulated else [(0.0, env.render())]  # the recorder films t = 0
        total, steps, info = 0.0, 0, {}
        for steps in range(1, max_steps + 1):
            a = action if action is not None else rng.uniform(-1, 1, shape).astype(np.float32)
            _, reward, terminated, truncated, info = env.step(a)
            total += reward
            if simulated:
                frames += recorded
                recorded.clear()
            else:
                frames.append((float(info.get("time_used", steps)), env.render()))
            if progress is not None:
                progress(steps, len(frames))
            if terminated or truncated:
                break
        frames.append((frames[-1][0], env.render()))
    finally:
        env.close()
    outcome = "survived" if info.get("survived") else "dropped" if info.get("dropped") else "failed"
    images = [_caption(f, [env_id, f"t = {t:6.2f} s"]) for t, f in frames[:-1]]
    images.append(_caption(frames[-1][1], [env_id, f"{outcome}, return {total:.3f}"]))
    out.parent.mkdir(parents=True, exist_ok=True)
    from PIL import Image

    pictures = [Image.fromarray(x) for x in images]
    pictures[0].save(
        out, save_all=True, append_images=pictures[1:], duration=int(1000 / fps), loop=0
    )
    return {
        "env": env_id,
        "seed": seed,
        "steps": steps,
        "frames": len(images),
        "return": float(total),
        "survived": bool(info.get("survived", False)),
        "dropped": bool(info.get("dropped", False)),
        **{k: float(info[k]) for k in ("G1", "G2", "G3") if k in info},
        "path": str(out),
    }
