"""The shuttle-entry paper's figures 1-6 from a :class:`~controllers.reproduction.ShuttleStudy`.

Analysis is in :mod:`controllers.reproduction`; this module only draws it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from controllers.figures import pyplot, save_figure
from controllers.reproduction import ShuttleStudy

__all__ = ["plot_shuttle_study"]


def plot_shuttle_study(study: ShuttleStudy, out_dir: str | Path, tag: str) -> list[Path]:
    """Draw the paper's figures 1-6 for one study into ``out_dir`` (PNG).

    Returns the files written: ``{tag}_fig1_trajectory.png`` ... ``{tag}_fig6_error_bound.png``.
    """
    plt = pyplot()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    m, p = study.model, study.model.profile
    x = m.xi
    files = []

    fig, ax = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    for a, (y, lab) in zip(ax, ((p.altitude / 1e3, "altitude (km)"),
                                (p.velocity / 1e3, "speed (km/s)"),
                                (np.rad2deg(p.flight_path_angle), "flight-path angle (deg)"),
                                (m.delta, "delta = rho S L / 2m")), strict=True):
        a.plot(x, y)
        a.set_ylabel(lab)
        a.grid(alpha=0.3)
    ax[3].set_yscale("log")
    ax[-1].set_xlabel("xi (reference lengths)")
    fig.suptitle(f"Fig. 1: trajectory against xi - {p.name}")
    files.append(save_figure(fig, out / f"{tag}_fig1_trajectory.png"))

    k = study.cases["sine-like"].gms.clock
    fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    ax[0].semilogy(x, np.abs(k.real))
    ax[0].set_ylabel("|k_r| (decay per xi)")
    ax[1].semilogy(x, np.abs(k.imag))
    ax[1].set_ylabel("k_i (rad per xi)")
    ax[-1].set_xlabel("xi")
    for a in ax:
        a.grid(alpha=0.3)
    fig.suptitle("Fig. 2: the complex clock k = k_r + i k_i")
    files.append(save_figure(fig, out / f"{tag}_fig2_clock.png"))

    for n, name in ((3, "sine-like"), (4, "cosine-like"), (5, "forced")):
        c = study.cases[name]
        fig, ax = plt.subplots(2, 1, figsize=(9, 7))
        for a, sl in zip(ax, (slice(None), slice(0, x.size // 3)), strict=True):
            a.plot(x[sl], c.numerical[sl], "k-", lw=2.0, label="numerical")
            a.plot(x[sl], c.gms.total[sl], "C1--", lw=1.2, label="GMS-total")
            a.plot(x[sl], c.gms.fast[sl], "C2:", lw=1.0, label="GMS-fast")
            a.plot(x[sl], c.gms.frozen[sl], "C3-", lw=0.6, alpha=0.6, label="frozen")
            a.set_ylabel("alpha perturbation")
            a.grid(alpha=0.3)
            lim = 1.3 * np.max(np.abs(c.numerical[sl]))
            a.set_ylim(-lim, lim)
        ax[0].legend(fontsize=8, ncol=4)
        ax[1].set_xlabel("xi")
        ax[1].set_title("first third of the profile", fontsize=9)
        e = c.errors
        fig.suptitle(f"Fig. {n}: {name} solution - max rel. error: GMS-total {e['total']:.1e}, "
                     f"GMS-fast {e['fast']:.1e}, frozen {e['frozen']:.1e}", fontsize=10)
        files.append(save_figure(fig, out / f"{tag}_fig{n}_{name}.png"))

    fig, ax = plt.subplots(figsize=(8, 5))
    for name, col in (("sine-like", "C0"), ("cosine-like", "C1")):
        c = study.cases[name]
        ax.semilogy(x, np.abs(c.gms.total - c.numerical), col, lw=0.7,
                    label=f"|GMS-total - numerical| ({name})")
        ax.semilogy(x, c.gms.error_bound, col + "--", lw=1.5, label=f"error bound ({name})")
    ax.set_xlabel("xi")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Fig. 6: error against the Olver-type bound")
    files.append(save_figure(fig, out / f"{tag}_fig6_error_bound.png"))
    return files
