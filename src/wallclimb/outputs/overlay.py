"""Text and colour keys drawn over video frames: run name, time, height and each effector's state."""

from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from wallclimb.climbing.states import EndEffectorState
from wallclimb.outputs.palette import EFFECTOR_SHORT, rgb255, state_label, state_rgb


@lru_cache(maxsize=8)
def _font(size: int) -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    try:
        return ImageFont.load_default(size=size)
    except (TypeError, OSError):  # Pillow built without FreeType: fixed-size bitmap font
        return ImageFont.load_default()


def draw_overlay(
    frame: np.ndarray,
    title: str,
    time_s: float,
    height_gain_m: float,
    effectors: Sequence[str],
    states: Sequence[int],
) -> np.ndarray:
    """Return ``frame`` (H, W, 3 uint8) with the status box (top left) and the state legend (bottom)."""
    h = frame.shape[0]
    size = max(10, round(h / 30))
    font = _font(size)
    pad = max(3, size // 3)
    line = size + pad
    img = Image.fromarray(frame).convert("RGBA")
    layer = Image.new("RGBA", img.size, (0, 0, 0, 0))
    d = ImageDraw.Draw(layer)

    # Status box: title, time, height gained, one row per effector with its state colour.
    rows = [title, f"t {time_s:6.2f} s   height {height_gain_m:+.2f} m"]
    box_w = max(int(d.textlength(r, font=font)) for r in rows) + 2 * pad
    box_w = max(box_w, int(d.textlength("RH  Gave-Up", font=font)) + size + 3 * pad)
    box_h = line * (len(rows) + len(effectors)) + pad
    d.rectangle((pad, pad, pad + box_w, pad + box_h), fill=(0, 0, 0, 150))
    y = 2 * pad
    for r in rows:
        d.text((2 * pad, y), r, font=font, fill=(255, 255, 255, 255))
        y += line
    for name, code in zip(effectors, states, strict=True):
        colour = rgb255(state_rgb(code))
        d.rectangle((2 * pad, y + 2, 2 * pad + size - 2, y + size), fill=(*colour, 255))
        label = f"{EFFECTOR_SHORT.get(name, name)}  {state_label(code)}"
        d.text((3 * pad + size, y), label, font=font, fill=(255, 255, 255, 255))
        y += line

    # Legend strip along the bottom: every state's colour.
    x = pad
    y = h - line - pad
    items = list(EndEffectorState)
    legend_w = sum(int(d.textlength(state_label(s), font=font)) + size + 3 * pad for s in items) + pad
    d.rectangle((pad, y - pad // 2, pad + legend_w, h - pad // 2), fill=(0, 0, 0, 130))
    x = 2 * pad
    for s in items:
        colour = rgb255(state_rgb(s))
        d.rectangle((x, y + 2, x + size - 2, y + size), fill=(*colour, 255))
        x += size + pad
        d.text((x, y), state_label(s), font=font, fill=(255, 255, 255, 255))
        x += int(d.textlength(state_label(s), font=font)) + 2 * pad
    out = Image.alpha_composite(img, layer).convert("RGB")
    return np.asarray(out)
