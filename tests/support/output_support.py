"""Checks that a run's output file holds what its kind promises, not just that it exists.

By suffix: a CSV reads with pandas to at least one row (and the columns asked for), JSON and
YAML parse to something non-empty, a Markdown file has text, a PDF starts with ``%PDF``, a
PNG decodes to a figure-sized picture that is not blank and a GIF to an animation whose
frames change.
A figure drafted by :mod:`figure_support` (its PNG and PDF hold the placeholder bytes
``DRAFT_FIGURE``) passes only where the caller says the run drafted its figures.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path

import numpy as np
import pandas as pd
import yaml
from figure_support import DRAFT_FIGURE
from PIL import Image, ImageSequence

#: A picture whose pixels differ from its most common colour on less than this share is blank.
MIN_DRAWN_FRACTION = 0.02
#: A figure's PNG narrower or lower than this is not a plot (a title or a legend alone: a
#: tight bounding box around nothing else); the project's figures are 400 px and more.
MIN_FIGURE_SIDE_PX = 150


def pixels(path: Path) -> np.ndarray:
    """The PNG's pixels as RGB, (height, width, 3) uint8; fails on a file that does not decode."""
    if path.read_bytes() == DRAFT_FIGURE:
        raise AssertionError(f"{path.name}: a drafted figure where the run draws its figures")
    with Image.open(path) as im:
        assert im.format == "PNG", f"{path.name}: a {im.format} file, not a PNG"
        return np.asarray(im.convert("RGB"))


def drawn_fraction(rgb: np.ndarray) -> float:
    """Share of the pixels that differ from the picture's most common colour (its background)."""
    packed = (rgb[..., 0].astype(np.int32) << 16) | (rgb[..., 1].astype(np.int32) << 8)
    packed |= rgb[..., 2]
    _, counts = np.unique(packed, return_counts=True)
    return 1.0 - counts.max() / packed.size


def colourful_fraction(rgb: np.ndarray, spread: int = 40) -> float:
    """Share of the pixels with a hue (channels ``spread`` apart): none in black, white or
    grey text, some in any rendered scene or coloured plot line."""
    channels = rgb.astype(np.int16)
    return float((channels.max(axis=-1) - channels.min(axis=-1) > spread).mean())


def assert_not_blank(rgb: np.ndarray, name: str, min_fraction: float = MIN_DRAWN_FRACTION):
    """Not one colour, and a meaningful share of the pixels off the background."""
    fraction = drawn_fraction(rgb)
    assert fraction > 0, f"{name}: a single colour {rgb.reshape(-1, 3)[0].tolist()}"
    assert fraction >= min_fraction, f"{name}: only {fraction:.2%} of the pixels are drawn"


def check_png(path: Path, drafted: bool = False) -> None:
    """A figure: at least ``MIN_FIGURE_SIDE_PX`` each way, not blank (or drafted, if allowed)."""
    if drafted and path.read_bytes() == DRAFT_FIGURE:
        return
    rgb = pixels(path)
    assert min(rgb.shape[:2]) >= MIN_FIGURE_SIDE_PX, (
        f"{path.name}: {rgb.shape[1]}x{rgb.shape[0]} px"
    )
    assert_not_blank(rgb, path.name)


def gif_frames(path: Path) -> list[np.ndarray]:
    """Every frame of the GIF as RGB."""
    with Image.open(path) as im:
        assert im.format == "GIF", f"{path.name}: a {im.format} file, not a GIF"
        return [np.asarray(frame.convert("RGB")) for frame in ImageSequence.Iterator(im)]


def check_gif(path: Path) -> None:
    """More than one frame, none blank, and not all the same picture."""
    frames = gif_frames(path)
    assert len(frames) > 1, f"{path.name}: {len(frames)} frame"
    for k, frame in enumerate(frames):
        assert_not_blank(frame, f"{path.name} frame {k}")
    assert any(not np.array_equal(frames[0], f) for f in frames[1:]), f"{path.name}: frozen"


def check_output(path: Path, *, drafted: bool = False, columns: Iterable[str] = ()) -> None:
    """``path`` holds a file of its suffix's kind (see the module docstring).

    ``drafted``: the run drafted its figures, so a PNG or PDF may be the placeholder.
    ``columns``: a CSV must have at least these.
    """
    path = Path(path)
    assert path.is_file(), f"{path}: missing"
    suffix = path.suffix.lower()
    if suffix == ".csv":
        table = pd.read_csv(path)
        assert len(table) >= 1, f"{path.name}: no rows"
        missing = set(columns) - set(table.columns)
        assert not missing, f"{path.name}: no column {sorted(missing)}"
    elif suffix == ".json":
        assert json.loads(path.read_text()) not in (None, {}, []), f"{path.name}: empty"
    elif suffix in (".yaml", ".yml"):
        assert yaml.safe_load(path.read_text()) not in (None, {}, []), f"{path.name}: empty"
    elif suffix == ".md":
        assert path.read_text().strip(), f"{path.name}: no text"
    elif suffix == ".pdf":
        head = path.read_bytes()
        assert head.startswith(b"%PDF") or (drafted and head == DRAFT_FIGURE), (
            f"{path.name}: not a PDF ({head[:16]!r})"
        )
    elif suffix == ".png":
        check_png(path, drafted)
    elif suffix == ".gif":
        check_gif(path)
    else:
        raise AssertionError(f"{path.name}: no check for {suffix!r} files")


def check_outputs(folder: Path, names: Iterable[str], *, drafted: bool = False) -> None:
    """:func:`check_output` on each of ``names`` under ``folder``."""
    for name in names:
        check_output(Path(folder) / name, drafted=drafted)
