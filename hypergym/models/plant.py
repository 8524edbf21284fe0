r"""The plant protocol: what an LTV model along a nominal gives the environments.

An environment owns no physics (``docs/ARCHITECTURE.md``). It asks a *plant* for the
continuous matrices of its steps, discretises them with :mod:`hypergym.models.discretize`,
adds disturbances, and computes reward and termination. A plant is an LTV model on one episode
grid,

.. math::

    \dot x = A(t; k) x + B(t; k) u + E(t; k) w ,

with ``x`` the state perturbations from the nominal, ``u`` the inputs, ``w`` the gusts and
``k`` a vector of scale factors on the physical parameters (density, aerodynamic derivatives,
inertia), on which the matrices depend through exact, affine-in-parts formulas.

To implement a new plant:

1. Build it from a nominal (a profile of :mod:`hypergym.trajectories`) and an
   :class:`~hypergym.models.discretize.EpisodeGrid`; keep the grid as ``grid``.
2. Name its signals: ``states``, ``inputs`` and ``gusts``, tuples of :class:`Signal` (name and
   SI unit), in the order of the columns of ``A``, ``B`` and ``E``.
3. Give the scheduling variables of its nominal on the grid boundaries, ``schedule`` of shape
   ``(n_steps + 1, len(schedule_names))``, with ``schedule_names`` (Signals).
4. Give the scale factors it supports, ``scale_keys`` (names ending in ``_scale``) and
   ``nominal_scales`` (all ones), and implement ``system(k, scales, with_gusts)``: ``A``, ``B``
   and ``E`` (or ``None`` without gusts) at the midpoints of steps ``k``, exact in the scales.
5. For turbulence, give ``dryden_channels`` (the channels of the Dryden field, of
   ``u v w p q r``, to simulate), ``gust_channels`` (those of them that make ``w``, in
   order), ``gust_divisors`` (``(n_steps + 1, len(gusts))``: ``w = dryden / divisor`` at
   each step boundary; ones where the channel is used as it is), ``span`` (m) and
   ``flight_condition(t) -> (V, h)`` (m/s, m) for the forming filters, held at the nominal's
   last value for times past its end.
6. Optionally give ``nonlinear_stepper()`` for a nonlinear-fidelity mode: a
   :class:`NonlinearStepper` on the grid.

:class:`~hypergym.models.pitch_plant.PitchPlant` and
:class:`~hypergym.models.minor_circle_plant.MinorCirclePlant` implement it.
"""

from __future__ import annotations

from typing import Any, NamedTuple, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from hypergym.models.discretize import EpisodeGrid

__all__ = ["LTVPlant", "NonlinearStepper", "Signal"]

FloatArray = NDArray[np.float64]


class Signal(NamedTuple):
    """A named signal and its SI unit."""

    name: str
    unit: str


class NonlinearStepper(Protocol):
    """A plant's nonlinear model on its grid, for ``fidelity="nonlinear"``.

    Its states are its own (for example the planar or the 6-DoF state), one row per env; the
    env keeps them and reports their :meth:`perturbation` as its state.
    """

    def initial(self, x0: FloatArray, k: Any = 0) -> FloatArray:
        """States ``(N, .)`` with the perturbations ``x0 (N, n)`` at step boundaries ``k``."""
        ...

    def step(self, S: FloatArray, k: Any, u: FloatArray, w: FloatArray | None) -> FloatArray:
        """States ``S`` after one control step from boundaries ``k``.

        ``u (N, m)`` are the input perturbations (SI), ``w (N, n_gusts)`` the gust inputs or
        None, both held over the step.
        """
        ...

    def perturbation(self, S: FloatArray, k: Any) -> FloatArray:
        """The perturbations ``(N, n)`` of states ``S`` at step boundaries ``k``."""
        ...


@runtime_checkable
class LTVPlant(Protocol):
    """An LTV plant on an episode grid (the numbered contract is in the module docstring)."""

    grid: EpisodeGrid
    states: tuple[Signal, ...]
    inputs: tuple[Signal, ...]
    gusts: tuple[Signal, ...]
    schedule_names: tuple[Signal, ...]
    scale_keys: tuple[str, ...]
    gust_channels: tuple[str, ...]
    dryden_channels: tuple[str, ...]
    span: float
    nominal_scales: tuple[float, ...]

    def __hash__(self) -> int:
        """Identity hash (the environments cache transitions per plant)."""
        ...

    @property
    def schedule(self) -> FloatArray:
        """Scheduling variables at the step boundaries, ``(n_steps + 1, n_schedule)``."""
        ...

    @property
    def gust_divisors(self) -> FloatArray:
        """``w = dryden / divisor`` at the step boundaries, ``(n_steps + 1, n_gusts)``."""
        ...

    def system(self, k: NDArray[np.intp], scales: tuple[float, ...] | FloatArray,
               with_gusts: bool) -> tuple[FloatArray, FloatArray, FloatArray | None]:
        """``A``, ``B`` and ``E`` at the midpoints of steps ``k`` (SI)."""
        ...

    def flight_condition(self, t: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Airspeed (m/s) and altitude (m) of the nominal at times ``t`` (s)."""
        ...

    def nonlinear_stepper(self) -> NonlinearStepper | None:
        """The nonlinear-fidelity stepper on the grid, or None if the plant has none."""
        ...
