"""The closed-loop specification of the minor-circle designs and its target poles.

Each loop has a fast pair (short period, Dutch roll) and a slow pair (phugoid, roll/spiral).
:class:`ModeSpec` sets the damping and frequency of both target pairs from the open-loop
frozen eigenvalues; :func:`target_poles` turns them into poles, and :func:`open_loop` gives
the open-loop eigenvalues, pair frequencies and discriminants the targets are built from
(:mod:`controllers.design.minor_circle` has the design notes).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from controllers.gms.clock import ComplexArray, FloatArray

__all__ = [
    "GAUGE_STATES",
    "LOOPS",
    "PAIRS",
    "SLOW_DEFAULT",
    "ModeSpec",
    "open_loop",
    "pair_poles",
    "slow_pair",
    "target_poles",
]

Loop = Literal["long", "lat"]
Slow = Literal["auto", "placed", "open"]

LOOPS: tuple[str, ...] = ("long", "lat")
"""The two loops: ``"long"`` (elevon) and ``"lat"`` (aileron and rudder)."""
PAIRS: dict[str, tuple[str, str]] = {"long": ("short_period", "phugoid"),
                                     "lat": ("dutch_roll", "roll_spiral")}
"""Names of the (fast, slow) pair of each loop."""
GAUGE_STATES: dict[str, tuple[int, int]] = {"long": (1, 0), "lat": (0, 3)}
"""Output state of the (fast, slow) pair's eigenvector gauge: alpha, u; beta, phi."""
SLOW_DEFAULT: dict[str, str] = {"long": "open", "lat": "placed"}
"""What ``ModeSpec(slow="auto")`` means per loop (:mod:`controllers.design.minor_circle`)."""


@dataclass(frozen=True)
class ModeSpec:
    """Closed-loop specification of both pairs of a loop.

    The design notes are those of :mod:`controllers.design.minor_circle`.

    Parameters
    ----------
    zeta : float
        Damping ratio of both target pairs (-), in (0, 1).
    kappa : float
        Fast-pair natural frequency as a multiple of the open-loop fast-pair frequency (-).
    slow_floor : float
        Floor of the slow-pair frequency as a fraction of the open-loop fast-pair frequency
        (-), in [0, kappa) (zero only with a positive ``slow_kappa``).
    r_max : float
        Validity limit of the first-order correction (-), positive.
    slow : {"auto", "placed", "open"}
        The slow pair: ``"placed"`` at the targets (``slow_floor``), ``"open"`` left at its
        open-loop frozen eigenvalues (only the fast pair is placed and specified);
        ``"auto"``: ``"open"`` for ``"long"`` (the elevon cannot move ``theta`` where
        ``cos(phi) ~ 0``, and the phugoid loop belongs to thrust, which is not used),
        ``"placed"`` for ``"lat"`` (notes of :mod:`controllers.design.minor_circle`).
    slow_kappa : float
        Slow-pair frequency as a multiple of its open-loop frequency (-), non-negative:
        ``omega_s = hypot(slow_kappa Omega_s, slow_floor Omega_f)``. The default 1 keeps the
        open-loop frequency under the floor; a thrust design that moves the phugoid on its own
        time scale takes a small floor and ``slow_kappa > 1`` (the gains moving the phugoid
        grow with its target frequency).
    slow_omega : float
        A constant term of the slow-pair frequency (rad/s), non-negative:
        ``omega_s = sqrt((slow_kappa Omega_s)^2 + (slow_floor Omega_f)^2 + slow_omega^2)``.
        Default 0. A speed loop closed by thrust against the env's constant cost weights has
        its optimal (LQR) phugoid at a nearly constant frequency along the circle, while the
        open-loop phugoid slows six-fold (:data:`controllers.compare.scenarios.
        MC_SPEC_THRUST`).
    slow_taper : bool
        Taper the placed slow pair's frequency toward its open-loop frequency where moving it
        would need more gain than the fast pair's placement (a nearly uncontrollable slow
        mode, e.g. the pitch attitude where the bank passes 90 deg): with ``rho`` the gain
        the slow move adds over the gain of the slow pair placed at its open-loop frequency,
        relative to the latter (Frobenius norms in the design's input units), the slow
        frequency becomes ``Omega_s + w (omega_s - Omega_s)``, ``w = (1 + rho^4)^(-1/4)``
        (about 1 where ``rho < 0.5``, about ``1/rho`` where ``rho >> 1``: the added gain
        stays about the fast pair's). Default False
        (:mod:`controllers.design.slow_taper`).
    """

    zeta: float = 0.7
    kappa: float = 2.0
    slow_floor: float = 0.25
    r_max: float = 0.25
    slow: Slow = "auto"
    slow_kappa: float = 1.0
    slow_omega: float = 0.0
    slow_taper: bool = False

    def slow_mode(self, loop: str) -> str:
        """The slow-pair choice (``"placed"`` or ``"open"``) for ``loop``."""
        return SLOW_DEFAULT[loop] if self.slow == "auto" else self.slow

    def __post_init__(self) -> None:
        if self.slow not in ("auto", "placed", "open"):
            raise ValueError(f"slow={self.slow!r}: use 'auto', 'placed' or 'open'")
        for name in ("zeta", "kappa", "slow_floor", "r_max", "slow_kappa", "slow_omega"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float | np.integer | np.floating) \
                    or not np.isfinite(v):
                raise ValueError(f"{name}={v!r} must be a finite number")
        if not 0.0 < self.zeta < 1.0:
            raise ValueError(f"zeta={self.zeta!r} must lie in (0, 1) (complex target pairs)")
        if not self.kappa > 0:
            raise ValueError(f"kappa={self.kappa!r} must be positive")
        if not 0.0 <= self.slow_floor < self.kappa:
            raise ValueError(f"slow_floor={self.slow_floor!r} must lie in [0, kappa="
                             f"{self.kappa!r}) so the slow target stays below the fast one")
        if not self.slow_kappa >= 0:
            raise ValueError(f"slow_kappa={self.slow_kappa!r} must be non-negative")
        if not isinstance(self.slow_taper, bool | np.bool_):
            raise ValueError(f"slow_taper={self.slow_taper!r} must be a bool")
        if not self.slow_omega >= 0:
            raise ValueError(f"slow_omega={self.slow_omega!r} must be non-negative (rad/s)")
        if self.slow_floor == 0 and self.slow_kappa == 0 and self.slow_omega == 0:
            raise ValueError("slow_floor, slow_kappa and slow_omega are all zero: the slow "
                             "target would have zero frequency")
        if not self.r_max > 0:
            raise ValueError(f"r_max={self.r_max!r} must be positive")

    def frequencies(self, open_fast: ArrayLike, open_slow: ArrayLike) -> FloatArray:
        """Target natural frequencies ``(..., 2)`` (rad/s) of the (fast, slow) pair.

        Parameters
        ----------
        open_fast, open_slow : array_like
            Open-loop pair frequencies ``sqrt(|lambda_a lambda_b|)`` (rad/s).
        """
        of = np.asarray(open_fast, dtype=float)
        os_ = np.asarray(open_slow, dtype=float)
        # hypot(x, 0) = |x| exactly: without slow_omega the targets are those of before
        slow = np.hypot(np.hypot(self.slow_kappa * os_, self.slow_floor * of), self.slow_omega)
        return np.stack([self.kappa * of, slow], axis=-1)


def pair_poles(omega: FloatArray, zeta: float) -> ComplexArray:
    """Poles ``(..., 4)`` [fast+, fast-, slow+, slow-] of pairs with frequencies ``omega``."""
    s = omega * (-zeta + 1j * np.sqrt(1 - zeta**2))
    return np.stack([s[..., 0], s[..., 0].conj(), s[..., 1], s[..., 1].conj()], axis=-1)


def slow_pair(lam: ComplexArray) -> ComplexArray:
    """Slow pair ``(n, 2)`` of modulus-sorted eigenvalues, continuous through a turning point.

    Ordered (+imag, -imag) while complex, (larger, smaller) once real.
    """
    pair = lam[:, 2:4]
    key = np.where(pair.imag != 0, -pair.imag, -pair.real)
    return np.asarray(np.take_along_axis(pair, np.argsort(key, axis=1), axis=1), dtype=complex)


def target_poles(omega: FloatArray, zeta: float, open_slow: ComplexArray | None) -> ComplexArray:
    """Target poles ``(n, 4)``: specified fast pair, then the slow pair (placed or open)."""
    p = pair_poles(omega, zeta)
    if open_slow is not None:
        p[:, 2:] = open_slow
    return p


def open_loop(A: FloatArray) -> tuple[ComplexArray, FloatArray, FloatArray, FloatArray,
                                        FloatArray]:
    """Open-loop eigenvalues (decreasing modulus), pair frequencies and discriminants.

    Frequencies ``sqrt|p|`` and discriminants ``s^2 - 4 p`` of the (fast, slow) pairs.
    """
    raw = np.asarray(np.linalg.eigvals(A), dtype=complex)
    lam = np.take_along_axis(raw, np.argsort(-np.abs(raw), axis=1), axis=1)
    prod = (lam[:, 0::2] * lam[:, 1::2]).real
    tr = (lam[:, 0::2] + lam[:, 1::2]).real
    disc = tr**2 - 4 * prod
    return (lam, np.sqrt(np.abs(prod[:, 0])), np.sqrt(np.abs(prod[:, 1])), disc[:, 0],
            disc[:, 1])
