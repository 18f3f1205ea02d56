"""Headless schematic frames of the analytic environments (``render_mode="rgb_array"``).

numpy only: an object in the grasp plane (a box for Preload, a disc for Regrasp), the pads at
their contacts, an arrow of the perturbation and bars of G1-G3 relative to the reference grasp.
Green pads: survived; red: dropped; grey: not yet tested. Every bar, the reference level, the
arrow and the in-hand sag are labelled in a 5x7 pixel font of the module's own (the core install
has no imaging library to draw text with).
"""

from __future__ import annotations

import numpy as np

HEIGHT, WIDTH = 240, 320
SCALE = 2000.0  # pixels per metre
BACKGROUND = (245, 245, 245)
OBJECT = (120, 150, 200)
PAD = {None: (140, 140, 140), True: (60, 170, 80), False: (210, 70, 60)}
ARROW = (230, 150, 30)
INK = (30, 30, 30)
LEVEL = (200, 40, 40)  # the reference level's label, legible over a bar

# A 5x7 pixel font: seven rows per glyph, bit 4 the leftmost column (upper case, digits and
# the few signs the labels use).
GLYPHS = {
    "0": (0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E),
    "1": (0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E),
    "2": (0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F),
    "3": (0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E),
    "4": (0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02),
    "5": (0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E),
    "6": (0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E),
    "7": (0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08),
    "8": (0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E),
    "9": (0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C),
    "A": (0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11),
    "B": (0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E),
    "C": (0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E),
    "D": (0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C),
    "E": (0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F),
    "F": (0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10),
    "G": (0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F),
    "H": (0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11),
    "I": (0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E),
    "J": (0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C),
    "K": (0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11),
    "L": (0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F),
    "M": (0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11),
    "N": (0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11),
    "O": (0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E),
    "P": (0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10),
    "Q": (0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D),
    "R": (0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11),
    "S": (0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E),
    "T": (0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04),
    "U": (0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E),
    "V": (0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04),
    "W": (0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A),
    "X": (0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11),
    "Y": (0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04),
    "Z": (0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F),
    ".": (0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C),
    "-": (0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00),
    "+": (0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00),
    "/": (0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00),
    ":": (0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00),
    "=": (0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00),
    "%": (0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03),
    " ": (0x00,) * 7,
}
GLYPH_WIDTH, GLYPH_HEIGHT, GLYPH_PITCH = 5, 7, 6  # px; pitch: a glyph and a blank column


def glyph(char: str) -> np.ndarray:
    """Return the (7, 5) boolean bitmap of one character of :data:`GLYPHS`."""
    try:
        rows = GLYPHS[char.upper()]
    except KeyError:
        raise ValueError(f"the schematic font has no glyph for {char!r}") from None
    return np.array([[(row >> (4 - col)) & 1 for col in range(GLYPH_WIDTH)] for row in rows], bool)


def text_width(text: str) -> int:
    """Return the width (px) of ``text`` in the schematic font."""
    return max(len(text) * GLYPH_PITCH - 1, 0)


# The bars' layout: three bars 12 px wide every 22 px at the right edge (room for a label of
# three letters under each), on a foot 20 px above the bottom, the reference level at the
# middle (the bars' full height is twice it)
BAR_LEFT, BAR_WIDTH, BAR_PITCH, BAR_FOOT = WIDTH - 66, 12, 22, HEIGHT - 20
LEVEL_ROW = HEIGHT // 2 - 10


class Canvas:
    """A small RGB raster with the grasp plane's centre of mass at the middle-left."""

    def __init__(self):
        self.image = np.empty((HEIGHT, WIDTH, 3), dtype=np.uint8)
        self.image[...] = BACKGROUND
        self.rows, self.cols = np.mgrid[0:HEIGHT, 0:WIDTH]
        self.centre = (HEIGHT // 2, WIDTH // 2 - 30)

    def pixel(self, x: float, z: float) -> tuple[float, float]:
        """Return the pixel (column, row) of a point (m) of the grasp plane."""
        return self.centre[0] - z * SCALE, self.centre[1] + x * SCALE

    def box(self, x0: float, z0: float, x1: float, z1: float, colour) -> None:
        """Fill an axis-aligned box between two corners (m)."""
        x0, x1 = min(x0, x1), max(x0, x1)
        z0, z1 = min(z0, z1), max(z0, z1)
        r0, c0 = self.pixel(x0, z1)
        r1, c1 = self.pixel(x1, z0)
        mask = (self.rows >= r0) & (self.rows <= r1) & (self.cols >= c0) & (self.cols <= c1)
        self.image[mask] = colour

    def disc(self, x: float, z: float, radius: float, colour) -> None:
        """Fill a disc (centre and radius in m)."""
        r, c = self.pixel(x, z)
        mask = (self.rows - r) ** 2 + (self.cols - c) ** 2 <= (radius * SCALE) ** 2
        self.image[mask] = colour

    def arrow(self, direction: float, label: str = "", length_px: float = 45.0) -> None:
        """Draw a direction (rad) as an arrow from the centre, ``label`` beyond its tip."""
        r, c = self.centre
        for s in np.linspace(0.0, 1.0, 60):
            rr = round(r - s * length_px * np.sin(direction))
            cc = round(c + s * length_px * np.cos(direction))
            if 0 <= rr < HEIGHT and 0 <= cc < WIDTH:
                self.image[max(rr - 1, 0) : rr + 2, max(cc - 1, 0) : cc + 2] = ARROW
        if label:  # centred on a point 14 px past the tip
            rr = r - (length_px + 14) * np.sin(direction) - GLYPH_HEIGHT / 2
            cc = c + (length_px + 14) * np.cos(direction) - text_width(label) / 2
            self.text(round(rr), round(cc), label, ARROW, BACKGROUND)

    def text(self, row: int, col: int, text: str, colour=INK, background=None) -> None:
        """Write ``text`` with its top-left corner at pixel ``(row, col)`` (clipped at the edge).

        ``background``: a colour to fill the text's box with first (a label over a drawing).
        """
        if background is not None:
            r0, c0 = max(row - 1, 0), max(col - 1, 0)
            self.image[r0 : row + GLYPH_HEIGHT + 1, c0 : col + text_width(text) + 1] = background
        for i, char in enumerate(text):
            rows, cols = np.nonzero(glyph(char))
            rows, cols = rows + row, cols + col + i * GLYPH_PITCH
            inside = (rows >= 0) & (rows < HEIGHT) & (cols >= 0) & (cols < WIDTH)
            self.image[rows[inside], cols[inside]] = colour

    def bars(self, values, labels=("G1", "G2", "G3"), level: str = "REF") -> None:
        """Three bars at the right edge, labelled: full height is twice the ``level`` line.

        By default ``G_i / G_i_ref``, each metric against the reference grasp's (the line).
        """
        for i, (v, label) in enumerate(zip(values, labels, strict=True)):
            height = int(np.clip(v / 2.0, 0.0, 1.0) * (HEIGHT - 40))
            c0 = BAR_LEFT + BAR_PITCH * i
            self.image[BAR_FOOT - height : BAR_FOOT, c0 : c0 + BAR_WIDTH] = (80, 80, 80)
            self.text(BAR_FOOT + 3, c0 + (BAR_WIDTH - text_width(label)) // 2, label)
        self.image[LEVEL_ROW, BAR_LEFT - 4 : WIDTH - 4] = (0, 0, 0)  # the reference level
        self.text(LEVEL_ROW - GLYPH_HEIGHT - 2, BAR_LEFT - 4, level, LEVEL)

    def caption(self, lines) -> None:
        """Write lines of text at the top-left corner (the sag, the time)."""
        for i, line in enumerate(lines):
            self.text(6 + (GLYPH_HEIGHT + 4) * i, 6, line)


def preload_frame(params: dict, result: dict | None, reference) -> np.ndarray:
    """Two pads squeezing a box; pads at the chosen offset once the episode is decided."""
    canvas = Canvas()
    w = params["half_width"]
    canvas.box(-w, -0.045, w, 0.045, OBJECT)
    if result is not None:
        x = result["offset"]
        colour = PAD[bool(result["survived"])]
        for sign in (1.0, -1.0):
            canvas.box(sign * w, x - 0.008, sign * (w + 0.006), x + 0.008, colour)
        canvas.arrow(params["direction"], "PERTURBATION")
        canvas.bars([result[k] / r for k, r in zip(("G1", "G2", "G3"), reference, strict=True)])
        canvas.caption([_sag_label(result["creep_displacement"])])
    return canvas.image


def _sag_label(sag: float) -> str:
    """Return the in-hand sag (m) as the schematic writes it, in micrometres."""
    return f"SAG {sag * 1e6:.1f} UM"


def regrasp_frame(params: dict, theta: float, result: dict | None, reference) -> np.ndarray:
    """Three pads on a disc at angles pi/2 and 3pi/2 -+ theta; the test result once it came."""
    canvas = Canvas()
    radius = params["radius"]
    canvas.disc(0.0, 0.0, radius, OBJECT)
    tested = result is not None and bool(result.get("perturbed"))
    colour = PAD[bool(result["survived"])] if tested else PAD[None]
    for phi in (np.pi / 2, 1.5 * np.pi - theta, 1.5 * np.pi + theta):
        canvas.disc((radius + 0.004) * np.sin(phi), (radius + 0.004) * np.cos(phi), 0.006, colour)
    if tested:
        canvas.arrow(params["direction"], "PERTURBATION")
        canvas.bars([result[k] / r for k, r in zip(("G1", "G2", "G3"), reference, strict=True)])
    return canvas.image


def preload_schematic(task, params: dict, state: dict, info: dict | None) -> np.ndarray:
    """Return the Preload record's frame: :func:`preload_frame` with the reference grasp."""
    return preload_frame(params, info, task.reference)


def regrasp_schematic(task, params: dict, state: dict, info: dict | None) -> np.ndarray:
    """Return the Regrasp record's renderer: :func:`regrasp_frame` at the state's angle."""
    return regrasp_frame(params, float(task.theta(state["theta_index"])), info, task.reference)


def tactile_preload_schematic(task, params: dict, state: dict, info: dict | None) -> np.ndarray:
    """Return the Tactile Preload frame: the box, the pads once closed, what the pads read.

    Pads grey until the placement, then green (placed) or red (not); the arrow is the
    placement's load direction. The bars show the creep the pads read: contact radius and
    indentation relative to their first reading, and the shear over the fixture's clearance
    (RAD, IND, SHR; the line is 1). The caption: pad 1's shear reading, the sag at the
    placement once it came.
    """
    canvas = Canvas()
    w = params["half_width"]
    canvas.box(-w, -0.045, w, 0.045, OBJECT)
    canvas.arrow(params["direction"], "LOAD")
    if info is None:
        return canvas.image
    colour = PAD[bool(info["survived"])] if info.get("lifted") else PAD[None]
    for sign in (1.0, -1.0):
        x = info["offset"]
        canvas.box(sign * w, x - 0.008, sign * (w + 0.006), x + 0.008, colour)
    shear = task.sensor.physical(task.sensor.entry(state, "shear_1"), "shear_1")
    canvas.bars(
        [*_creep_ratios(task, state), shear / task.config["placement"]["translation"]],
        ("RAD", "IND", "SHR"),
        "1.0",
    )
    carried = info["transport_time"] > 0  # the placement came
    canvas.caption([_sag_label(info["sag"]) if carried else _shear_label(info["shear_1"])])
    return canvas.image


def _shear_label(shear: float) -> str:
    """Return pad 1's shear reading (m), the sag felt before the test, as written (um)."""
    return f"SHEAR READ {shear * 1e6:.1f} UM"


def _creep_ratios(task, state: dict) -> list:
    """Pad 1's contact radius and indentation over their oldest reading held: the creep."""
    sensor = task.sensor
    held = [j for j in range(task.history) if sensor.entry(state, "time", j) > -1.0]
    first = held[-1] if held else 0
    ratios = []
    for key in ("radius_1", "indentation_1"):
        old = sensor.physical(sensor.entry(state, key, first), key)
        new = sensor.physical(sensor.entry(state, key), key)
        ratios.append(new / old if old > 0 else 0.0)
    return ratios


def tactile_regrasp_schematic(task, params: dict, state: dict, info: dict | None) -> np.ndarray:
    """Return the Tactile Regrasp frame: the sphere, the three pads, what fingertip 1 reads.

    Pads grey until the insertion, then green (inserted) or red (not); the arrow is the press
    axis. The bars: fingertip 1's contact radius and indentation relative to their first
    reading, and the drift in the hand over the fixture's clearance (RAD, IND, DRF; the line
    is 1). The caption: fingertip 1's shear reading, the sag at the insertion once it came.
    """
    canvas = Canvas()
    radius = params["radius"]
    canvas.disc(0.0, 0.0, radius, OBJECT)
    canvas.arrow(params["axis"], "PRESS")
    done = info is not None and info["t_t"] > info["held"]  # the insertion came
    colour = PAD[bool(info["survived"])] if done else PAD[None]
    index = round(float(np.ravel(state["theta_index"])[0]))
    theta = float(task.thetas[index])
    for phi in (np.pi / 2, 1.5 * np.pi - theta, 1.5 * np.pi + theta):
        canvas.disc((radius + 0.004) * np.sin(phi), (radius + 0.004) * np.cos(phi), 0.006, colour)
    drift = float(info["drift"]) if info is not None else 0.0
    clearance = task.config["placement"]["translation"]
    canvas.bars([*_creep_ratios(task, state), abs(drift) / clearance], ("RAD", "IND", "DRF"), "1.0")
    if info is not None:
        canvas.caption([_sag_label(info["sag"]) if done else _shear_label(info["shear_1"])])
    return canvas.image
