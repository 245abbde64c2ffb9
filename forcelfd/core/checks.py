"""Small checks and message helpers shared by every layer (no dependencies but NumPy and forcelfd.core.errors)."""

from __future__ import annotations

import math
import os
import stat
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .errors import ForceLfDError

__all__ = ["MAX_LISTED", "brief", "finite_number", "listing", "not_a_regular_file", "require_regular_file"]

#: Most items a message lists (a header of 40,000 unknown columns is summarised, not copied).
MAX_LISTED = 10


def finite_number(v: object) -> bool:
    """True for a finite real number (not a bool); False, not an exception, for ints too large for a float."""
    if isinstance(v, bool) or not isinstance(v, int | float | np.integer | np.floating):
        return False
    try:
        return math.isfinite(float(v))
    except OverflowError:
        return False


def brief(v: object, limit: int = 40) -> str:
    """``repr(v)``, shortened for messages when it is long (e.g. a 400-digit integer)."""
    text = repr(v)
    return text if len(text) <= limit else f"{text[: limit // 2]}... ({len(text)} characters)"


def listing(items: Sequence[str], limit: int = MAX_LISTED) -> str:
    """``a, b, c``; ``a, b, ... and 39,990 more`` when there are more than ``limit``."""
    shown = ", ".join(brief(x, 60) if len(x) > 60 else x for x in items[:limit])
    return shown if len(items) <= limit else f"{shown}, ... and {len(items) - limit:,} more"


def not_a_regular_file(path: Path) -> str | None:
    """None for a regular file (or a link to one); else what ``path`` is, for messages ("missing", "a folder")."""
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        return "missing (broken symbolic link)" if os.path.islink(path) else "missing"
    except OSError as exc:
        return f"unreadable ({exc.strerror or exc})"
    if stat.S_ISREG(mode):
        return None
    kind = ("a folder" if stat.S_ISDIR(mode) else "a FIFO (named pipe)" if stat.S_ISFIFO(mode)
            else "a character device" if stat.S_ISCHR(mode) else "a block device" if stat.S_ISBLK(mode)
            else "a socket" if stat.S_ISSOCK(mode) else "not a regular file")
    return f"{kind} (a symbolic link to {os.path.realpath(path)})" if os.path.islink(path) else kind


def require_regular_file(path: Path, missing: str, expected: str) -> Path:
    """``path`` when it is a regular file (or a link to one), else a ForceLfDError naming it:
    ``"<path>: <missing>"`` when nothing is there, ``"<path>: <expected>, but this is <what it is>"`` otherwise
    (e.g. ``missing="model file not found"``, ``expected="a model must be a .npz file"``)."""
    kind = not_a_regular_file(path)
    if kind is None:
        return path
    if kind.startswith("missing"):
        raise ForceLfDError(f"{path}: {missing}")
    raise ForceLfDError(f"{path}: {expected}, but this is {kind}")
