"""The analytic schematic frames label what they draw (its 5x7 pixel font read back)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from visco_gym.envs import schematic

# Glyphs drawn by hand here (not taken from the module): '#' is ink.
HAND_DRAWN = {
    "G": (" ### ", "#   #", "#    ", "# ###", "#   #", "#   #", " ####"),
    "1": ("  #  ", " ##  ", "  #  ", "  #  ", "  #  ", "  #  ", " ### "),
    "R": ("#### ", "#   #", "#   #", "#### ", "# #  ", "#  # ", "#   #"),
    "U": ("#   #", "#   #", "#   #", "#   #", "#   #", "#   #", " ### "),
    "M": ("#   #", "## ##", "# # #", "# # #", "#   #", "#   #", "#   #"),
    ".": ("     ", "     ", "     ", "     ", "     ", " ##  ", " ##  "),
}


def test_the_font_has_distinct_legible_glyphs():
    bitmaps = {c: schematic.glyph(c) for c in schematic.GLYPHS}
    assert all(b.shape == (7, 5) for b in bitmaps.values())
    assert all(b.any() for c, b in bitmaps.items() if c != " ")
    packed = [b.tobytes() for b in bitmaps.values()]
    assert len(set(packed)) == len(packed)  # no two characters look alike
    for char, rows in HAND_DRAWN.items():
        expected = np.array([[cell == "#" for cell in row] for row in rows])
        assert np.array_equal(schematic.glyph(char), expected), char
    with pytest.raises(ValueError, match="no glyph for '@'"):
        schematic.glyph("@")


def read_text(image: np.ndarray, row: int, col: int, count: int, colour) -> str:
    """Read ``count`` characters of the schematic font written in ``colour`` from (row, col)."""
    ink = np.all(image == np.asarray(colour, np.uint8), axis=2)
    out = ""
    for i in range(count):
        c0 = col + i * schematic.GLYPH_PITCH
        cell = ink[row : row + 7, c0 : c0 + 5]
        match = [c for c in schematic.GLYPHS if np.array_equal(schematic.glyph(c), cell)]
        out += match[0] if match else "?"
    return out


def find_text(image: np.ndarray, text: str, colour) -> list[tuple[int, int]]:
    """Return every (row, col) at which ``text`` is written in ``colour``."""
    ink = np.all(image == np.asarray(colour, np.uint8), axis=2)
    windows = np.lib.stride_tricks.sliding_window_view(ink, (7, 5))
    rows, cols = np.nonzero(np.all(windows == schematic.glyph(text[0]), axis=(2, 3)))
    return [
        (int(r), int(c))
        for r, c in zip(rows, cols, strict=True)
        if read_text(image, r, c, len(text), colour) == text
    ]


def _frames(env_id: str, seed: int) -> list:
    """``(frame, info)`` after every step of a random episode."""
    env = gym.make(env_id, render_mode="rgb_array")
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    out = []
    while True:
        a = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
        *_, terminated, truncated, info = env.step(a)
        out.append((env.render(), info))
        if terminated or truncated:
            return out


LABELS = {
    "visco_gym/PreloadAnalytic-v0": (("G1", "G2", "G3"), "REF"),
    "visco_gym/RegraspAnalytic-v0": (("G1", "G2", "G3"), "REF"),
    "visco_gym/TactilePreloadAnalytic-v0": (("RAD", "IND", "SHR"), "1.0"),
    "visco_gym/TactileRegraspAnalytic-v0": (("RAD", "IND", "DRF"), "1.0"),
}


@pytest.mark.parametrize("env_id", sorted(LABELS))
def test_the_schematic_labels_its_bars_level_and_sag(env_id):
    """At an episode's end: each bar's label under it (in bar order, left to right, under the
    bar's columns), the reference level's label above its line, and the in-hand sag of the
    test in micrometres as ``info`` gives it (Preload: the weight's displacement in the grasp,
    the tactile tasks: the sag at the placement); Regrasp's has no sag."""
    for seed in (1, 2):
        frames = _frames(env_id, seed)
        frame, info = frames[-1]
        bar_labels, level = LABELS[env_id]
        spots = [find_text(frame, label, schematic.INK) for label in bar_labels]
        assert all(len(s) == 1 for s in spots), (env_id, spots)
        cols = [s[0][1] for s in spots]
        assert cols == sorted(cols) and all(r > frame.shape[0] - 25 for ((r, _),) in spots)
        for (_, col), label in zip((s[0] for s in spots), bar_labels, strict=True):
            width = schematic.text_width(label)
            bar = frame[frame.shape[0] - 21, col - 2 : col + width + 2]  # the bars' foot row
            assert (np.all(bar == 80, axis=1)).sum() >= 8  # a bar stands over its label
        assert len(find_text(frame, level, schematic.LEVEL)) == 1
        if "Regrasp" in env_id and "Tactile" not in env_id:
            assert find_text(frame, "SAG", schematic.INK) == []
            continue
        sag = info["creep_displacement"] if "creep_displacement" in info else info["sag"]
        expected = f"SAG {sag * 1e6:.1f} UM"
        assert read_text(frame, 6, 6, len(expected), schematic.INK) == expected
        for frame, info in frames[:-1]:  # before the test: the shear the pad reads
            expected = f"SHEAR READ {info['shear_1'] * 1e6:.1f} UM"
            assert read_text(frame, 6, 6, len(expected), schematic.INK) == expected
