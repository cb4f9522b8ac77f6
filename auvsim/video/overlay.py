"""How the replay videos draw on top of the model: user geoms in the 3-D scene, and text and
a scale bar in the image. What is drawn is decided elsewhere (trails, markers, hud).

Trails, the desired path, desired-heading lines, the current arrow and top-view markers are
user geoms appended to the renderer's mjvScene after `update_scene`. Text is drawn into the
frame with PIL (a dependency of matplotlib, which auvsim requires) in DejaVu Sans Mono, which
ships with matplotlib; monospaced digits keep the numbers from jittering.
"""

import importlib.util
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from PIL import Image, ImageDraw, ImageFont

_IDENTITY = np.eye(3).reshape(-1)
_ZERO3 = np.zeros(3)
NOTE_RGB = (0.92, 0.92, 0.92)  # the note and the scale bar


@dataclass(frozen=True)
class Segments:
    """Straight pieces from start to end (MuJoCo world coordinates), drawn as lines."""

    start: np.ndarray  # (n, 3)
    end: np.ndarray  # (n, 3)
    rgba: np.ndarray  # (n, 4)
    width_px: float

    def __len__(self) -> int:
        return len(self.start)


@dataclass(frozen=True)
class Connector:
    """One geom from one point to another: a line (width in pixels) or an arrow (radius in m)."""

    kind: mujoco.mjtGeom
    start: np.ndarray
    end: np.ndarray
    rgba: np.ndarray
    width: float


class GeomLayer:
    """Appends user geoms to an mjvScene each frame.

    The static part (the desired path and the trail pieces already complete) only grows, so it
    is kept in the scene's geom buffer behind the model's geoms and only new pieces are written:
    mjv_updateScene rewrites the model geoms and leaves the rest of the buffer alone. Setting a
    geom from Python costs about 8 us, which would otherwise dominate long trails.
    """

    def __init__(self, scene: mujoco.MjvScene, static: Segments):
        self._scene = scene
        self._static = static
        self._base = -1  # the model's geom count when the static part was written
        self._written = 0

    def draw(self, n_static: int, dynamic: list[Connector]) -> None:
        """Show the first n_static static segments and these dynamic geoms."""
        scn = self._scene
        if scn.ngeom != self._base or n_static < self._written:
            self._base, self._written = scn.ngeom, 0
        s = self._static
        for i in range(self._written, n_static):
            _set(scn.geoms[self._base + i], mujoco.mjtGeom.mjGEOM_LINE, s.width_px,
                 s.start[i], s.end[i], s.rgba[i])  # fmt: skip
        self._written = n_static
        scn.ngeom = self._base + n_static
        for c in dynamic:
            if scn.ngeom >= scn.maxgeom:
                break
            _set(scn.geoms[scn.ngeom], c.kind, c.width, c.start, c.end, c.rgba)
            scn.ngeom += 1


def _set(geom: mujoco.MjvGeom, kind: mujoco.mjtGeom, width: float, start, end, rgba) -> None:
    mujoco.mjv_initGeom(geom, kind, _ZERO3, _ZERO3, _IDENTITY, np.asarray(rgba, np.float32))
    mujoco.mjv_connector(geom, kind, width, start, end)


class TextOverlay:
    """Lines of text on a darkened box in the top-left corner, a note in the top right and a
    scale bar in the bottom left.

    The font is monospaced, so each character is rendered once by PIL into a cell of fixed
    width and lines are put together from the cached cells: drawing whole lines with PIL every
    frame cost about 1 ms a line, twice as much.
    """

    def __init__(self, width: int, height: int):
        self._width, self._height = width, height
        size = max(9, round(height / 32))
        self._font = ImageFont.truetype(str(_font_path()), size)
        ascent, descent = self._font.getmetrics()
        self._cell = (ascent + descent, round(self._font.getlength("0")))
        self._pad, self._step = size // 2, round(size * 1.25)
        self._glyphs: dict[str, np.ndarray] = {}

    def box_height(self, n_lines: int) -> int:
        """Pixels from the top that a box of n_lines covers."""
        return 2 * self._pad + self._step * (n_lines - 1) + self._cell[0]

    def draw(self, frame: np.ndarray, lines: list[tuple[str, tuple]], note: str = "") -> None:
        """Draw (text, rgb 0-1) lines into the frame (height, width, 3 uint8), in place."""
        masks = [self._mask(text) for text, _ in lines]
        self._darken(frame, 0, 0, max(m.shape[1] for m in masks), len(lines))
        for i, (mask, (_, rgb)) in enumerate(zip(masks, lines, strict=True)):
            self._blend(frame, mask, self._pad + i * self._step, self._pad, rgb)
        if note:
            mask = self._mask(note)
            left = self._width - 2 * self._pad - mask.shape[1]
            self._darken(frame, 0, left, mask.shape[1], 1)
            self._blend(frame, mask, self._pad, left + self._pad, NOTE_RGB)

    def draw_scale_bar(self, frame: np.ndarray, length_px: int, label: str) -> None:
        """A bar length_px long with end ticks and its label, bottom left on a darkened box
        box_height(1) high. The bar's first and last columns are its ends."""
        mask = self._mask(label)
        top = self._height - self.box_height(1)
        self._darken(frame, top, 0, length_px + self._pad + mask.shape[1], 1)
        middle = top + self.box_height(1) // 2
        thick, tick = max(1, self._cell[0] // 8), max(2, self._cell[0] // 4)
        left, color = self._pad, np.asarray(NOTE_RGB) * 255
        frame[middle - thick // 2 : middle - thick // 2 + thick, left : left + length_px] = color
        for x in (left, left + length_px - thick):  # the ticks, inside the bar's length
            frame[middle - tick : middle + tick + 1, x : x + thick] = color
        self._blend(frame, mask, top + self._pad, left + length_px + self._pad, NOTE_RGB)

    def _mask(self, text: str) -> np.ndarray:
        """The coverage (0-1) of a line of text: one cached cell per character."""
        for ch in text:
            if ch not in self._glyphs:
                cell = Image.new("L", self._cell[::-1])
                ImageDraw.Draw(cell).text((0, 0), ch, font=self._font, fill=255)
                self._glyphs[ch] = np.asarray(cell, dtype=np.float32) / 255.0
        return np.hstack([self._glyphs[ch] for ch in text])

    def _darken(self, frame: np.ndarray, top: int, left: int, text_w: int, n_lines: int) -> None:
        """Halve the brightness behind the text: cheaper than alpha blending."""
        rows = slice(max(top, 0), top + self.box_height(n_lines))
        frame[rows, max(left, 0) : left + text_w + 2 * self._pad] >>= 1

    def _blend(self, frame: np.ndarray, mask: np.ndarray, top: int, left: int, rgb) -> None:
        h, w = min(mask.shape[0], self._height - top), min(mask.shape[1], self._width - left)
        if h <= 0 or w <= 0:
            return
        a = mask[:h, :w, None]
        region = frame[top : top + h, left : left + w]
        color = 255.0 * np.asarray(rgb[:3], dtype=np.float32)
        region[...] = (region * (1.0 - a) + color * a).astype(np.uint8)


def _font_path() -> Path:
    """DejaVu Sans Mono from matplotlib's data, found without importing matplotlib (slow)."""
    spec = importlib.util.find_spec("matplotlib")
    return Path(spec.origin).parent / "mpl-data" / "fonts" / "ttf" / "DejaVuSansMono.ttf"
