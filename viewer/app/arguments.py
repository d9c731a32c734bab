"""Command-line argument types shared by the main command line and its added commands.

:mod:`viewer.app.cli` and :mod:`viewer.app.commands_digitize` both read ``--size``; the
type lives here so that neither imports the other back.
"""

from __future__ import annotations

import argparse

__all__ = ["parse_size"]


def parse_size(text: str) -> tuple[int, int]:
    """``"1024x768"`` → ``(1024, 768)``.

    Examples
    --------
    >>> parse_size("640x480")
    (640, 480)
    """
    from viewer.scene.model import MAX_IMAGE_SIDE

    parts = text.lower().replace("×", "x").split("x")
    try:
        width, height = (int(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected WIDTHxHEIGHT in pixels (e.g. 1024x768), got {text!r}") from None
    if not (0 < width <= MAX_IMAGE_SIDE and 0 < height <= MAX_IMAGE_SIDE):
        raise argparse.ArgumentTypeError(
            f"expected sides of 1 to {MAX_IMAGE_SIDE} pixels, got {text!r}")
    return width, height
