"""Matplotlib rendering of a pitch episode, headless-safe.

Frames are drawn on a :class:`matplotlib.figure.Figure` with the Agg canvas (no pyplot, no
display, no global backend change): the angle-of-attack and pitch-rate perturbations and the
elevon deflection against time, titled with the flight condition. ``"human"`` mode shows the
same frame in a pyplot window, and only if a display is available; without one it does
nothing (one INFO message on the ``hypergym`` logger, no warning), so a headless run, or
``check_env`` on a headless machine, never fails or warns.
"""

from __future__ import annotations

import logging
import os
import sys
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["FRAME_SIZE", "PitchRenderer", "display_available"]

_log = logging.getLogger("hypergym")

FRAME_SIZE = (360, 560)
"""Frame height and width (pixels)."""
_DPI = 80


def display_available() -> bool:
    """Whether a graphical display can be opened (X11/Wayland, macOS or Windows)."""
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


class PitchRenderer:
    """Draw pitch-episode frames.

    Parameters
    ----------
    t_span : tuple of float
        Episode start and end (s).
    limits : tuple of float
        Divergence limits (deg, deg/s), the vertical range of the state panel.
    delta_e_max : float
        Limit of the plotted input (deg).
    labels : tuple of str
        Legends of the two plotted states.
    input_label : str
        Axis label of the plotted input.
    """

    def __init__(self, t_span: tuple[float, float], limits: tuple[float, float],
                 delta_e_max: float, labels: tuple[str, str] = ("d_alpha (deg)", "d_q (deg/s)"),
                 input_label: str = "delta_e (deg)") -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        h, w = FRAME_SIZE
        self.fig = Figure(figsize=(w / _DPI, h / _DPI), dpi=_DPI)
        self.canvas = FigureCanvasAgg(self.fig)
        ax1, ax2 = self.fig.subplots(2, 1, sharex=True)
        (self._la,) = ax1.plot([], [], lw=1.2, label=labels[0])
        (self._lq,) = ax1.plot([], [], lw=1.0, label=labels[1])
        (self._lu,) = ax2.plot([], [], lw=1.0, color="C2")
        self._axes = (ax1, ax2)
        self._caps = (max(limits), delta_e_max)
        ax1.legend(loc="upper right", fontsize=8)
        ax1.grid(alpha=0.3)
        ax2.set_ylabel(input_label)
        ax2.set_xlabel("t (s)")
        ax2.grid(alpha=0.3)
        ax1.set_xlim(*t_span)
        self._title = ax1.set_title("t = 0 s")
        self.fig.tight_layout()
        self._window: Any = None
        self._warned = False

    def frame(self, t: ArrayLike, x_deg: ArrayLike, u_deg: ArrayLike,
              title: str) -> NDArray[np.uint8]:
        """Return an ``(H, W, 3)`` uint8 frame of the history ``t`` (s), ``x`` (deg), ``u``."""
        tt = np.asarray(t, dtype=float)
        xx = np.asarray(x_deg, dtype=float).reshape(-1, 2)
        self._la.set_data(tt, xx[:, 0])
        self._lq.set_data(tt, xx[:, 1])
        uu = np.asarray(u_deg, dtype=float)
        self._lu.set_data(tt[1:], uu)
        # vertical range: the data (at least +-1 deg), at most the divergence / elevon limits
        for ax, data, cap in zip(self._axes, (xx, uu), self._caps, strict=True):
            peak = float(np.nanmax(np.abs(data), initial=0.0)) if data.size else 0.0
            top = min(cap, max(1.0, 1.15 * peak)) if np.isfinite(peak) else cap
            ax.set_ylim(-top, top)
        self._title.set_text(title)
        self.canvas.draw()
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()

    def can_show(self) -> bool:
        """Whether :meth:`show` can open a window (logs once at INFO level if not)."""
        if display_available():
            return True
        if not self._warned:
            _log.info("render_mode='human' needs a display; none found, not rendering")
            self._warned = True
        return False

    def show(self, image: NDArray[np.uint8], fps: float) -> None:
        """Show a frame in a window (call only if :meth:`can_show`)."""
        import matplotlib.pyplot as plt

        if self._window is None:
            fig = plt.figure("hypergym")
            self._window = (fig, fig.add_axes((0.0, 0.0, 1.0, 1.0)).imshow(image))
            fig.axes[0].set_axis_off()
        else:
            self._window[1].set_data(image)
        plt.pause(1.0 / fps)

    def close(self) -> None:
        """Close the window, if one was opened."""
        if self._window is not None:
            import matplotlib.pyplot as plt

            plt.close(self._window[0])
            self._window = None


def _plotted(spec: Any) -> tuple[list[int], int]:
    """The two leading angle-or-rate states of a spec and its first surface input."""
    angles = [i for i, f in enumerate(spec.to_obs) if f != 1.0][:2]
    surface = next(i for i, s in enumerate(spec.plant.inputs) if s.unit == "rad")
    return angles, surface


def renderer_for(spec: Any) -> PitchRenderer:
    """A renderer of an env spec: its two leading angle-or-rate states and first surface."""
    j, i = _plotted(spec)
    names = [spec.obs_names[jj] for jj in j]
    return PitchRenderer((spec.t0, spec.t0 + spec.n_steps * spec.dt),
                         (float(spec.obs_high[j[0]]), float(spec.obs_high[j[1]])),
                         float(spec.u_max[i]) * 180.0 / np.pi, (names[0], names[1]),
                         f"{spec.plant.inputs[i].name} (deg)")


def episode_frame(renderer: PitchRenderer, spec: Any, history: list[tuple[float, Any, Any]],
                  k: int, prefix: str = "") -> NDArray[np.uint8]:
    """A frame of an episode's ``history`` of ``(t (s), x (SI), u (SI))`` at step ``k``."""
    j, i = _plotted(spec)
    if history:
        t = np.array([h[0] for h in history])
        xs = np.array([np.asarray(h[1])[j] for h in history]) * spec.to_obs[j]
        us = np.array([np.asarray(h[2])[i] for h in history[1:]]) * 180.0 / np.pi
    else:
        t, xs, us = np.array([spec.t0]), np.zeros((1, 2)), np.zeros(0)
    row = spec.schedule_rows[min(k, spec.n_steps)]
    n = spec.n_states
    sched = "   ".join(f"{name} {row[n + 1 + c]:.3g}" for c, name in
                       enumerate(s.name for s in spec.plant.schedule_names))
    return renderer.frame(t, xs, us, f"{prefix}t = {t[-1]:.1f} s   {sched}")
