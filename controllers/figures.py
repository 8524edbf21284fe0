"""Shared plumbing of the studies' figures: a headless pyplot and a safe save.

The figure functions themselves live with the reports they illustrate
(:mod:`controllers.reproduction_figures`, :mod:`controllers.minor_circle_study.report`).
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

from controllers.files import atomic_write_bytes

__all__ = ["pyplot", "save_figure"]


def pyplot() -> Any:
    """``matplotlib.pyplot`` on the Agg backend unless one is already chosen (no display)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig: Any, path: Path, dpi: int = 100) -> Path:
    """Lay out, write and close ``fig``; the file appears whole or not at all.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    path : pathlib.Path
        Target file; its suffix names the format (``.png``).
    dpi : int
        Resolution (dots per inch).

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    fig.tight_layout()
    buf = io.BytesIO()
    try:
        fig.savefig(buf, dpi=dpi, format=path.suffix.lstrip(".") or None)
    finally:
        pyplot().close(fig)
    return atomic_write_bytes(path, buf.getvalue())
