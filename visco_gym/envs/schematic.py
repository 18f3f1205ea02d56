"""Headless schematic frames of the analytic environments (``render_mode="rgb_array"``).

numpy only: an object in the grasp plane (a box for Preload, a disc for Regrasp), the pads at
their contacts, an arrow of the perturbation and bars of G1-G3 relative to the reference grasp.
Green pads: survived; red: dropped; grey: not yet tested.
"""

from __future__ import annotations

import numpy as np

HEIGHT, WIDTH = 240, 320
SCALE = 2000.0  # pixels per metre
BACKGROUND = (245, 245, 245)
OBJECT = (120, 150, 200)
PAD = {None: (140, 140, 140), True: (60, 170, 80), False: (210, 70, 60)}
ARROW = (230, 150, 30)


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

    def arrow(self, direction: float, length_px: float = 45.0) -> None:
        """Draw the perturbation's direction (rad) as an arrow from the centre."""
        r, c = self.centre
        for s in np.linspace(0.0, 1.0, 60):
            rr = round(r - s * length_px * np.sin(direction))
            cc = round(c + s * length_px * np.cos(direction))
            if 0 <= rr < HEIGHT and 0 <= cc < WIDTH:
                self.image[max(rr - 1, 0) : rr + 2, max(cc - 1, 0) : cc + 2] = ARROW

    def bars(self, values) -> None:
        """G_i / G_i_ref as three bars at the right edge (full height = 2x the reference)."""
        for i, v in enumerate(values):
            height = int(np.clip(v / 2.0, 0.0, 1.0) * (HEIGHT - 40))
            c0 = WIDTH - 60 + 18 * i
            self.image[HEIGHT - 20 - height : HEIGHT - 20, c0 : c0 + 12] = (80, 80, 80)
        self.image[HEIGHT // 2 - 10, WIDTH - 64 : WIDTH - 4] = (0, 0, 0)  # the reference level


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
        canvas.arrow(params["direction"])
        canvas.bars([result[k] / r for k, r in zip(("G1", "G2", "G3"), reference, strict=True)])
    return canvas.image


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
        canvas.arrow(params["direction"])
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
    (the reference line is 1).
    """
    canvas = Canvas()
    w = params["half_width"]
    canvas.box(-w, -0.045, w, 0.045, OBJECT)
    canvas.arrow(params["direction"])
    if info is None:
        return canvas.image
    colour = PAD[bool(info["survived"])] if info.get("lifted") else PAD[None]
    for sign in (1.0, -1.0):
        x = info["offset"]
        canvas.box(sign * w, x - 0.008, sign * (w + 0.006), x + 0.008, colour)
    shear = task.sensor.physical(task.sensor.entry(state, "shear_1"), "shear_1")
    canvas.bars([*_creep_ratios(task, state), shear / task.config["placement"]["translation"]])
    return canvas.image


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
    reading, and the drift in the hand over the fixture's clearance (the reference line is 1).
    """
    canvas = Canvas()
    radius = params["radius"]
    canvas.disc(0.0, 0.0, radius, OBJECT)
    canvas.arrow(params["axis"])
    done = info is not None and info["t_t"] > info["held"]  # the insertion came
    colour = PAD[bool(info["survived"])] if done else PAD[None]
    index = round(float(np.ravel(state["theta_index"])[0]))
    theta = float(task.thetas[index])
    for phi in (np.pi / 2, 1.5 * np.pi - theta, 1.5 * np.pi + theta):
        canvas.disc((radius + 0.004) * np.sin(phi), (radius + 0.004) * np.cos(phi), 0.006, colour)
    drift = float(info["drift"]) if info is not None else 0.0
    clearance = task.config["placement"]["translation"]
    canvas.bars([*_creep_ratios(task, state), abs(drift) / clearance])
    return canvas.image
