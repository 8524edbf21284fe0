"""Plain-text tables and matplotlib figures for reports (headless-safe)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from hypergym.trajectories import EntryProfile

__all__ = ["format_table", "plot_profiles"]


def format_table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    """Format rows as an aligned plain-text (Markdown-compatible) table."""
    cells = [[str(h) for h in header]] + [
        [f"{c:.6g}" if isinstance(c, float) else str(c) for c in row] for row in rows
    ]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    lines = ["| " + " | ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)) + " |"
             for r in cells]
    lines.insert(1, "|" + "|".join("-" * (w + 2) for w in widths) + "|")
    return "\n".join(lines)


def plot_profiles(profiles: Sequence[EntryProfile], path: str | Path) -> Path:
    """Plot altitude, speed, flight-path angle, alpha and bank against t and against xi.

    Parameters
    ----------
    profiles : sequence of EntryProfile
        Trajectories to overlay.
    path : str or Path
        Output image file (PNG); its folder is created.

    Returns
    -------
    Path
        The file written.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    rows = [
        ("altitude", 1e-3 / 0.3048, "altitude (kft)"),
        ("velocity", 1e-3 / 0.3048, "speed (kft/s)"),
        ("flight_path_angle", 180 / np.pi, "flight-path angle (deg)"),
        ("alpha", 180 / np.pi, "alpha (deg)"),
        ("bank", 180 / np.pi, "bank (deg)"),
    ]
    fig, axes = plt.subplots(len(rows), 2, figsize=(11, 12), sharex="col")
    for p in profiles:
        for i, (name, scale, label) in enumerate(rows):
            y = getattr(p, name) * scale
            axes[i, 0].plot(p.t, y, label=p.name)
            axes[i, 1].plot(p.xi, y, label=p.name)
            axes[i, 0].set_ylabel(label)
    for ax in axes.ravel():
        ax.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel("time t (s)")
    axes[-1, 1].set_xlabel("reference lengths flown xi (-)")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("Nominal re-entry trajectories")
    fig.tight_layout()
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
