"""``climb.png`` drawn with Pillow: COM height over time above one state strip per effector, grips marked.

Every ``wallclimb run`` writes this plot, and for a short run importing matplotlib (about 0.3 s)
and drawing with it (about 0.1 s) took longer than everything else together. This module draws the
same figure with Pillow alone (imported in milliseconds) in a few tens of milliseconds: the layout,
fonts (matplotlib's DejaVu Sans, read from its package data without importing it), colours and
line widths of the matplotlib version, at :data:`SUPERSAMPLE` times the size and then averaged down
(box filter), so that lines and text are anti-aliased and uniform areas (state bars, legend
swatches) keep their exact colours.

Axis ticks are "nice" numbers: the step is :math:`m \\cdot 10^k` with :math:`m \\in \\{1, 2, 2.5, 5\\}`,
the smallest giving at most :data:`MAX_TICKS` intervals; the COM axis spans the data plus 5 %
either side (matplotlib's default margins), the time axis exactly the run.
"""

from __future__ import annotations

import importlib.util
import math
from functools import lru_cache
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from wallclimb.climbing.states import EndEffectorState
from wallclimb.outputs.atomic import atomic_path
from wallclimb.outputs.palette import EFFECTOR_SHORT, rgb255, state_label, state_rgb
from wallclimb.outputs.timeline import grips, state_runs
from wallclimb.outputs.trajectory import Trajectory

PLOT_FILE = "climb.png"
CLIMB_SIZE_PX = (1200, 750)
"""Width and height of ``climb.png``."""
SUPERSAMPLE = 3
"""Drawn at this many times the size, then averaged down (anti-aliasing)."""
MAX_TICKS = {"x": 10, "y": 9}
PT_PX = 100 / 72
"""Pixels per typographic point (the matplotlib version's 100 dpi)."""
_MAX_LINE_POINTS = 20000
_FRAME = {"left": 0.048, "right": 0.99, "top": 0.967, "bottom": 0.105, "hspace": 0.05}
"""Axes placement as fractions of the figure (matplotlib's ``subplots_adjust``), COM axes 3 : strips 2."""
COM_RGB = (0x1F, 0x3B, 0x73)
FALL_RGB = (0xC0, 0x39, 0x2B)
GRID_RGB = (0xE7, 0xE7, 0xE7)
"""matplotlib's grid colour #b0b0b0 at alpha 0.3 on white."""
TEXT_RGB = (0, 0, 0)


@lru_cache(maxsize=8)
def _font(size_pt: float) -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    """DejaVu Sans at ``size_pt`` (scaled for supersampling), from matplotlib's data; Pillow's own else."""
    px = size_pt * PT_PX * SUPERSAMPLE
    spec = importlib.util.find_spec("matplotlib")  # finds the package without importing it
    for folder in (spec.submodule_search_locations or []) if spec is not None else []:
        path = Path(folder) / "mpl-data" / "fonts" / "ttf" / "DejaVuSans.ttf"
        if path.is_file():
            return ImageFont.truetype(str(path), round(px))
    return ImageFont.load_default(size=round(px))


def nice_ticks(lo: float, hi: float, max_ticks: int) -> tuple[np.ndarray, int]:
    """Tick positions within ``[lo, hi]`` and the decimals to print them with (see the module docstring)."""
    span = max(hi - lo, 1e-12)
    raw = span / max_ticks
    mag = 10.0 ** math.floor(math.log10(raw))
    mult = next(m for m in (1.0, 2.0, 2.5, 5.0, 10.0) if span / (m * mag) <= max_ticks + 1e-9)
    step = mult * mag
    first = math.ceil(lo / step - 1e-9) * step
    ticks = np.arange(first, hi + step * 1e-9, step)
    decimals = max(0, -math.floor(math.log10(step) + 1e-12)) + (1 if mult == 2.5 else 0)
    return ticks, decimals


def _decimate(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """At most about ``_MAX_LINE_POINTS`` points, keeping each stride's extremes (no lost peaks)."""
    n = len(t)
    if n <= _MAX_LINE_POINTS:
        return np.asarray(t), np.asarray(y)
    stride = int(np.ceil(n / (_MAX_LINE_POINTS / 2)))
    m = (n // stride) * stride
    yb = np.asarray(y[:m]).reshape(-1, stride)
    tb = np.asarray(t[:m]).reshape(-1, stride)
    lo, hi = yb.argmin(axis=1), yb.argmax(axis=1)
    first, second = np.minimum(lo, hi), np.maximum(lo, hi)
    r = np.arange(len(yb))
    tt = np.stack([tb[r, first], tb[r, second]], axis=1).ravel()
    yy = np.stack([yb[r, first], yb[r, second]], axis=1).ravel()
    return np.append(tt, t[-1]), np.append(yy, y[-1])


class _Axes:
    """A data-to-pixel mapping of one axes box (pixels of the supersampled canvas)."""

    def __init__(self, box: tuple[float, float, float, float], xlim: tuple[float, float], ylim: tuple[float, float]):
        self.x0, self.y0, self.x1, self.y1 = box  # left, top, right, bottom
        self.xlim, self.ylim = xlim, ylim

    def px(self, x: np.ndarray | float) -> np.ndarray:
        (a, b) = self.xlim
        return self.x0 + (np.asarray(x, dtype=float) - a) / (b - a) * (self.x1 - self.x0)

    def py(self, y: np.ndarray | float) -> np.ndarray:
        (a, b) = self.ylim
        return self.y1 - (np.asarray(y, dtype=float) - a) / (b - a) * (self.y1 - self.y0)


class _Painter:
    """Drawing helpers on the supersampled canvas; lengths are given in final pixels or points."""

    def __init__(self, size_px: tuple[int, int]) -> None:
        self.s = SUPERSAMPLE
        self.image = Image.new("RGB", (size_px[0] * self.s, size_px[1] * self.s), "white")
        self.draw = ImageDraw.Draw(self.image)

    def w(self, pt: float) -> int:
        """A line width of ``pt`` points in canvas pixels (at least 1)."""
        return max(1, round(pt * PT_PX * self.s))

    def text(self, xy: tuple[float, float], text: str, size_pt: float, anchor: str) -> None:
        self.draw.text(xy, text, fill=TEXT_RGB, font=_font(size_pt), anchor=anchor)

    def text_width(self, text: str, size_pt: float) -> float:
        return float(self.draw.textlength(text, font=_font(size_pt)))

    def vertical_text(self, xy: tuple[float, float], text: str, size_pt: float) -> None:
        """``text`` turned a quarter left, its centre at ``xy``."""
        font = _font(size_pt)
        left, top, right, bottom = font.getbbox(text)
        strip = Image.new("L", (math.ceil(right - left) + 4, math.ceil(bottom - top) + 4), 0)
        ImageDraw.Draw(strip).text((2 - left, 2 - top), text, fill=255, font=font)
        turned = strip.rotate(90, expand=True)
        x, y = round(xy[0] - turned.width / 2), round(xy[1] - turned.height / 2)
        self.image.paste(Image.new("RGB", turned.size, TEXT_RGB), (x, y), turned)

    def hline(self, x0: float, x1: float, y: float, rgb: tuple[int, int, int], pt: float, dash: bool = False) -> None:
        width = self.w(pt)
        if not dash:
            self.draw.line([(x0, y), (x1, y)], fill=rgb, width=width)
            return
        on, off = 3.7 * pt * PT_PX * self.s, 1.6 * pt * PT_PX * self.s  # matplotlib's "--" pattern
        x = x0
        while x < x1:
            self.draw.line([(x, y), (min(x + on, x1), y)], fill=rgb, width=width)
            x += on + off

    def vline(self, x: float, y0: float, y1: float, rgb: tuple[int, int, int], pt: float) -> None:
        self.draw.line([(x, y0), (x, y1)], fill=rgb, width=self.w(pt))

    def frame(self, ax: _Axes) -> None:
        """The four spines (0.8 pt, black)."""
        self.draw.rectangle([ax.x0, ax.y0, ax.x1, ax.y1], outline=TEXT_RGB, width=self.w(0.8))

    def triangle_down(self, x: float, y: float, size_pt: float) -> None:
        r = size_pt * PT_PX * self.s / 2
        self.draw.polygon([(x - r, y - r), (x + r, y - r), (x, y + r)], fill=TEXT_RGB)

    def legend(
        self, entries: list[tuple[str, str, tuple[int, int, int]]], xy: tuple[float, float], anchor: str
    ) -> None:
        """A framed legend: ``(kind, label, rgb)`` with kind ``line``, ``dash``, ``patch`` or ``marker``.

        ``anchor`` ``"upper left"`` puts its top-left corner at ``xy``, ``"lower center"`` its bottom
        centre; one row for ``lower center``, one column otherwise (matplotlib's 9 pt legend metrics).
        """
        em = 9 * PT_PX * self.s
        handle, pad, gap = 2.0 * em, 0.4 * em, 0.8 * em
        row_h = 1.25 * em
        row = anchor == "lower center"
        widths = [handle + gap + self.text_width(label, 9) for _, label, _ in entries]
        width = (sum(widths) + 2.0 * em * (len(widths) - 1) if row else max(widths)) + 2 * pad + 0.4 * em
        height = (row_h if row else row_h * len(entries)) + 2 * pad
        x0 = xy[0] - width / 2 if row else xy[0]
        y0 = xy[1] - height if row else xy[1]
        self.draw.rounded_rectangle(
            [x0, y0, x0 + width, y0 + height],
            radius=0.2 * em,
            fill="white",
            outline=(0xCC, 0xCC, 0xCC),
            width=self.w(1),
        )
        x, y = x0 + pad + 0.2 * em, y0 + pad + row_h / 2
        for (kind, label, rgb), w in zip(entries, widths, strict=True):
            if kind == "patch":
                self.draw.rectangle([x, y - 0.35 * em, x + handle, y + 0.35 * em], fill=rgb)
            elif kind == "marker":
                self.triangle_down(x + handle / 2, y, math.sqrt(28))
            else:
                self.hline(x, x + handle, y, rgb, 1.6 if kind == "line" else 0.8, dash=kind == "dash")
            self.text((x + handle + gap, y), label, 9, "lm")
            if row:
                x += w + 2.0 * em
            else:
                y += row_h


def _ticks(p: _Painter, ax: _Axes, axis: str, labels: bool, grid: bool) -> None:
    """Tick marks (3.5 pt, outward), labels (10 pt) and grid lines of one axis."""
    lo, hi = ax.xlim if axis == "x" else ax.ylim
    ticks, decimals = nice_ticks(lo, hi, MAX_TICKS[axis])
    tick = 3.5 * PT_PX * p.s
    for v in ticks:
        if axis == "x":
            x = float(ax.px(v))
            if grid:
                p.vline(x, ax.y0, ax.y1, GRID_RGB, 0.8)
            p.vline(x, ax.y1, ax.y1 + tick, TEXT_RGB, 0.8)
            if labels:
                p.text((x, ax.y1 + 2 * tick), f"{v:.{decimals}f}", 10, "ma")
        else:
            y = float(ax.py(v))
            if grid:
                p.hline(ax.x0, ax.x1, y, GRID_RGB, 0.8)
            p.hline(ax.x0 - tick, ax.x0, y, TEXT_RGB, 0.8)
            if labels:
                p.text((ax.x0 - 2 * tick, y), f"{v:.{decimals}f}", 10, "rm")


Box = tuple[float, float, float, float]


def _boxes(size_px: tuple[int, int], s: int) -> tuple[Box, Box]:
    """Canvas boxes (left, top, right, bottom) of the COM axes and of the state strips."""
    w, h = size_px[0] * s, size_px[1] * s
    left, right = _FRAME["left"] * w, _FRAME["right"] * w
    top, bottom = (1 - _FRAME["top"]) * h, (1 - _FRAME["bottom"]) * h
    mean = (bottom - top) / (2 + _FRAME["hspace"])
    upper = 1.2 * mean  # height ratios 3 : 2 of two axes of mean height `mean`
    return (left, top, right, top + upper), (left, top + upper + _FRAME["hspace"] * mean, right, bottom)


def plot_climb(traj: Trajectory, path: Path) -> Path:
    """Write ``climb.png``: COM height against time above one state strip per effector, grips marked."""
    summary = traj.summary
    p = _Painter(CLIMB_SIZE_PX)
    box_a, box_b = _boxes(CLIMB_SIZE_PX, p.s)
    t, z = _decimate(np.asarray(traj.time_s), np.asarray(traj.com_height_m))
    start = float(summary.get("start_com_height_m", float(traj.com_height_m[0])))
    lo, hi = min(float(np.min(z)), start), max(float(np.max(z)), start)
    margin = 0.05 * (hi - lo) if hi > lo else max(0.05 * abs(hi), 0.01)
    xlim = (float(traj.start_s), max(float(traj.end_s), float(traj.start_s) + 1e-3))
    ax = _Axes(box_a, xlim, (lo - margin, hi + margin))
    k = len(traj.effector_names)
    gantt = _Axes(box_b, xlim, (-0.6, k - 0.1))  # the first effector's row (y = k - 1) at the top

    _ticks(p, ax, "y", labels=True, grid=True)
    _ticks(p, ax, "x", labels=False, grid=True)
    p.hline(ax.x0, ax.x1, float(ax.py(start)), (0x99, 0x99, 0x99), 0.8, dash=True)
    fall = summary.get("fall_time_s") if summary.get("fell") else None
    keep = (t >= xlim[0]) & (t <= xlim[1])
    points = np.stack([ax.px(t[keep]), ax.py(z[keep])], axis=1)
    p.draw.line([tuple(q) for q in points.tolist()], fill=COM_RGB, width=p.w(1.6), joint="curve")
    if fall is not None:
        p.vline(float(ax.px(fall)), ax.y0, ax.y1, FALL_RGB, 1.2)
    p.frame(ax)
    p.vertical_text((ax.x0 - 4.4 * 10 * PT_PX * p.s / 1.6, (ax.y0 + ax.y1) / 2), "COM height (m)", 10)
    entries = [("line", "whole-body COM", COM_RGB), ("dash", "start", (0x99, 0x99, 0x99))]
    entries += [("line", "fall detected", FALL_RGB)] if fall is not None else []
    em = 10 * PT_PX * p.s
    p.legend(entries, (ax.x0 + 0.5 * em, ax.y0 + 0.5 * em), "upper left")
    gain = summary.get("height_gain_m", float(traj.com_height_m[-1] - traj.com_height_m[0]))
    rate = summary.get("climb_rate_mps", gain / traj.duration_s if traj.duration_s > 0 else 0.0)
    title = f"{traj.strategy}: height gained {gain:+.2f} m in {traj.duration_s:.1f} s ({rate * 100:.1f} cm/s)"
    p.text(((ax.x0 + ax.x1) / 2, ax.y0 - 0.5 * em), title, 12, "ms")

    for e in range(k):
        row = k - 1 - e
        for run in state_runs(traj, e):
            a, b = float(gantt.px(run.start_s)), float(gantt.px(max(run.end_s, run.start_s + 1e-6)))
            top, bottom = float(gantt.py(row + 0.4)), float(gantt.py(row - 0.4))
            p.draw.rectangle([a, top, b, bottom], fill=rgb255(state_rgb(run.state)))
    taken = [g for g in grips(traj) if g.time_s > traj.start_s]  # the start grips are not "taken"
    for g in taken:
        p.triangle_down(float(gantt.px(g.time_s)), float(gantt.py(k - 1 - g.effector + 0.42)), math.sqrt(28))
    _ticks(p, gantt, "x", labels=True, grid=False)
    tick = 3.5 * PT_PX * p.s
    for e, name in enumerate(traj.effector_names):
        y = float(gantt.py(k - 1 - e))
        p.hline(gantt.x0 - tick, gantt.x0, y, TEXT_RGB, 0.8)
        p.text((gantt.x0 - 2 * tick, y), EFFECTOR_SHORT.get(name, name), 10, "rm")
    p.frame(gantt)
    p.text(((gantt.x0 + gantt.x1) / 2, gantt.y1 + 2 * tick + 1.3 * em), "time (s)", 10, "ma")
    handles = [("patch", state_label(s), rgb255(state_rgb(s))) for s in EndEffectorState]
    handles += [("marker", "grip taken", TEXT_RGB)] if taken else []
    p.legend(handles, (p.image.width / 2, p.image.height * (1 - 0.005)), "lower center")

    image = p.image.reduce(SUPERSAMPLE)
    with atomic_path(Path(path), suffix=".png") as tmp:
        # zlib level 1: a third of the default level's encoding time for a slightly larger file
        image.save(tmp, format="PNG", compress_level=1)
    return Path(path)
