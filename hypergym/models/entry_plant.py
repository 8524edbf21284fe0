"""The lateral loop of the generic entry's LTV model on an episode grid (an env plant).

:class:`EntryPlant` is :class:`~hypergym.models.minor_circle_plant.MinorCirclePlant` on an
entry: the same parameter-free parts of the 6-DoF linearisation
(:func:`~hypergym.models.minor_circle_parts.minor_circle_parts`, so the same randomisable
scale factors: density, aerodynamic forces and moments, inertia, control power), the same
loop rows and Dryden channels, about an :class:`~hypergym.models.entry_6dof.EntryNominal`
instead of a circle. Its scheduling variables are the Mach number, the nominal bank (deg) and
the dynamic pressure (kPa); the gusts' flight condition is the nominal's airspeed and
altitude, which both fall along the entry.
"""

from __future__ import annotations

from functools import cached_property, lru_cache

import numpy as np
from numpy.typing import NDArray

from hypergym.models.discretize import EpisodeGrid
from hypergym.models.entry_6dof import EntryNominal, entry_nominal
from hypergym.models.minor_circle_plant import MinorCirclePlant
from hypergym.models.plant import Signal

__all__ = ["EntryNominal", "EntryPlant", "entry_plant", "generic_entry_nominal"]

FloatArray = NDArray[np.float64]


class EntryPlant(MinorCirclePlant):
    """One loop (``"lat"``, ``"long"`` or ``"coupled"``, no thrust) along an entry nominal.

    Parameters
    ----------
    nominal : EntryNominal
        The entry flown by the 6-DoF model.
    loop : {"lat", "long", "coupled"}
        The loop.
    grid : EpisodeGrid
        The episode grid, within the nominal.
    """

    schedule_names: tuple[Signal, ...] = (Signal("mach", "-"), Signal("bank", "deg"),
                                          Signal("dynamic_pressure", "kPa"))

    def __init__(self, nominal: EntryNominal, loop: str, grid: EpisodeGrid) -> None:
        # the parts only read what both nominals have (t, states, control, vehicle, planet,
        # atmosphere); the circle-specific methods are replaced below
        super().__init__(nominal, loop, False, grid)  # type: ignore[arg-type]
        self.nominal = nominal

    @cached_property
    def schedule(self) -> FloatArray:
        """Mach number, nominal bank (deg) and dynamic pressure (kPa) at the boundaries."""
        p, t = self.nominal.profile, self.grid.boundaries
        return np.stack([np.asarray(p.interpolate("mach", t=t)),
                         np.rad2deg(np.asarray(p.interpolate("bank", t=t))),
                         np.asarray(p.interpolate("dynamic_pressure", t=t)) / 1e3], axis=1)

    def flight_condition(self, t: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Airspeed (m/s) and altitude (m) of the nominal at times ``t`` (s), held at its end."""
        n = self.nominal
        tt = np.minimum(np.asarray(t, dtype=float), n.t[-1])
        return np.interp(tt, n.t, n.local[:, 0]), np.interp(tt, n.t, n.local[:, 9])


@lru_cache(maxsize=2)
def generic_entry_nominal() -> EntryNominal:
    """The default :func:`~hypergym.trajectories.generic_entry` on the 6-DoF model.

    Lifted by :func:`~hypergym.models.entry_6dof.entry_nominal` on 801 points; built once per
    process.
    """
    from hypergym.trajectories import generic_entry

    return entry_nominal(generic_entry(), n_points=801)


@lru_cache(maxsize=16)
def entry_plant(nominal: EntryNominal, loop: str, grid: EpisodeGrid) -> EntryPlant:
    """The :class:`EntryPlant` of these arguments (built once per process)."""
    return EntryPlant(nominal, loop, grid)
