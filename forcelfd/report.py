"""Small reporting helpers: Markdown tables and JSON records of a notebook's key numbers."""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from .atomic import atomic_write
from .jsonio import jsonable

__all__ = ["markdown_table", "write_record", "read_records", "save_figure"]


def _cell(v: object, digits: int) -> str:
    if isinstance(v, float | np.floating):
        return "" if math.isnan(v) else f"{v:.{digits}f}"
    return str(v)


def markdown_table(df: pd.DataFrame, digits: int = 3) -> str:
    """A GitHub-flavoured Markdown table of a DataFrame (floats with ``digits`` decimals)."""
    head = "| " + " | ".join(map(str, df.columns)) + " |"
    rule = "|" + "|".join("---" for _ in df.columns) + "|"
    rows = ["| " + " | ".join(_cell(v, digits) for v in row) + " |" for row in df.itertuples(index=False)]
    return "\n".join([head, rule, *rows])


def write_record(path: str | os.PathLike[str], record: Mapping) -> Path:
    """Write a notebook's key numbers as JSON (atomically), so sweeps and the summary read numbers, not pixels."""
    path = Path(path)
    with atomic_write(path, "w", encoding="utf-8") as fh:
        json.dump(jsonable(record), fh, indent=2, sort_keys=True)
        fh.write("\n")
    return path


def read_records(folder: str | os.PathLike[str], pattern: str = "*.json") -> dict[str, dict]:
    """All JSON records in a folder, by file stem."""
    return {p.stem: json.loads(p.read_text(encoding="utf-8")) for p in sorted(Path(folder).glob(pattern))}


def save_figure(fig, name: str, folder: str | os.PathLike[str] | None = None, formats: tuple[str, ...] = ("png", "svg"),
                dpi: int = 120) -> list[Path]:
    """Save a matplotlib figure as ``<folder>/<name>.png`` and ``.svg`` (atomically, reproducible metadata).

    ``folder`` defaults to the repository's ``figures/``.
    """
    import matplotlib

    from .paths import figures_dir

    out = []
    folder = figures_dir(folder)
    for fmt in formats:
        path = folder / f"{name}.{fmt}"
        meta = {"Date": None} if fmt == "svg" else {"Software": None}
        # a fixed hash salt makes the SVG element ids (otherwise random per run) depend only on the content,
        # so re-running a notebook leaves an unchanged figure byte-identical (clean diffs)
        with atomic_write(path, "wb") as fh, matplotlib.rc_context({"svg.hashsalt": f"forcelfd:{name}"}):
            fig.savefig(fh, format=fmt, dpi=dpi, bbox_inches="tight", metadata=meta)
        out.append(path)
    return out
