r"""Optimised entry trajectories by direct collocation (Hermite-Simpson) with CasADi and IPOPT.

The problems are stated here; :mod:`hypergym.trajectories.collocation` transcribes and solves
them (Hermite-Simpson on a mesh of normalised time, IPOPT with the exact Hessian). Units are SI
and rad, but for the heat-rate limits, in Btu/ft^2/s as Betts states them.

:func:`betts_max_crossrange` is Betts' Shuttle maximum-crossrange benchmark (J. T. Betts,
*Practical Methods for Optimal Control*, pp. 247-256), with or without a limit on the
heat rate; :func:`min_heat_load_entry` minimises the total heat load between the same end
conditions. Both accept a sequence of node counts: each mesh is warm-started from the
solution on the previous one, and the change between the last two is reported as the
discretisation error.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from hypergym.atmosphere import ExponentialAtmosphere, betts_exponential
from hypergym.flight.planet import Planet, betts_earth
from hypergym.trajectories.collocation import EntryEndpoints, _Problem, _solve
from hypergym.trajectories.profile import EntryProfile
from hypergym.vehicles import Vehicle, shuttle_orbiter

__all__ = [
    "BETTS_HEAT_LIMITED",
    "BETTS_UNCONSTRAINED",
    "EntryEndpoints",
    "betts_max_crossrange",
    "min_heat_load_entry",
]

BETTS_UNCONSTRAINED = (2008.59, 34.1412)
"""Betts' published optimum without a heating limit: ``(t_f [s], final latitude [deg])``."""
BETTS_HEAT_LIMITED = (2198.67, 30.6255)
"""Betts' published optimum with ``q <= 70 Btu/ft^2/s``: ``(t_f [s], final latitude [deg])``."""


def betts_max_crossrange(
    heating_limit: float | None = None,
    n_nodes: int | Sequence[int] = 161,
    *,
    load_factor_limit: float | None = None,
    endpoints: EntryEndpoints | None = None,
    vehicle: Vehicle | None = None,
    atmosphere: ExponentialAtmosphere | None = None,
    planet: Planet | None = None,
    initial_guess: EntryProfile | None = None,
    max_iter: int = 1000,
    tol: float = 1e-8,
    samples_per_interval: int = 10,
) -> EntryProfile:
    """Betts' Shuttle maximum-crossrange entry: maximise the final latitude.

    Parameters
    ----------
    heating_limit : float or None
        Upper bound of the Betts heat rate (Btu/ft^2/s) imposed at every collocation point
        (mesh points and midpoints); Betts' constrained case uses 70. ``None``: no limit.
    n_nodes : int or sequence of int
        Points of the uniform Hermite-Simpson mesh (intervals + 1), at least 5. A sequence
        solves on each mesh in turn, each warm-started from the previous solution, and
        reports the change between the last two in ``meta["discretisation_error"]``.
    load_factor_limit : float or None
        Upper bound of the aerodynamic load factor ``sqrt(L^2 + D^2) / (m g0)`` (-); Betts'
        problem has none.
    endpoints : EntryEndpoints, optional
        End conditions and control bounds; default Betts' (see :class:`EntryEndpoints`).
    vehicle, atmosphere, planet
        Defaults :func:`~hypergym.vehicles.shuttle_orbiter`,
        :func:`~hypergym.atmosphere.betts_exponential`,
        :func:`~hypergym.flight.planet.betts_earth`.
    initial_guess : EntryProfile, optional
        Warm start, stretched to the normalised time; default linear interpolation between
        the end conditions with ``alpha`` = 17 deg, ``bank`` = -75 deg, ``t_f`` = 2000 s.
    max_iter, tol : int, float
        IPOPT iteration limit and tolerance (per mesh).
    samples_per_interval : int
        Samples of the returned profile per mesh interval.

    Returns
    -------
    EntryProfile
        SI units, sampled from the collocation polynomials (cubic states, quadratic
        controls). ``meta`` holds ``t_f`` (s), ``final_latitude_deg``, ``ipopt_status``,
        ``iterations``, ``solve_time_s`` (s, IPOPT only; ``setup_time_s`` builds the NLP),
        ``n_nodes``, ``peak_heat_rate`` (W/m^2; ``peak_heat_rate_btu_ft2_s`` on the samples,
        ``peak_heat_rate_nodes_btu_ft2_s`` at the collocation points), ``heat_load`` (J/m^2,
        also ``heat_load_btu_ft2``, Simpson's rule of the collocation),
        ``peak_load_factor_nodes``, ``mesh_history`` (one entry per mesh), with two or more
        meshes ``discretisation_error`` (``t_f``, ``final_latitude_deg``,
        ``heat_load_btu_ft2``: change between the last two) and the raw ``collocation``
        points (``t`` (s), ``state`` (SI, 7 x M), ``control`` (rad, 2 x M)).

    Raises
    ------
    ValueError
        For a limit that is not a positive finite number, or bad mesh or solver settings.
    RuntimeError
        If IPOPT does not converge (the message gives its return status).

    Notes
    -----
    Published optima: unconstrained ``t_f`` = 2008.59 s, final latitude 34.1412 deg
    (:data:`BETTS_UNCONSTRAINED`); with 70 Btu/ft^2/s ``t_f`` = 2198.67 s, 30.6255 deg
    (:data:`BETTS_HEAT_LIMITED`). Measured ``t_f`` (s) / latitude (deg) on uniform meshes:

    =====  ======================  ======================
    nodes  unconstrained           70 Btu/ft^2/s
    =====  ======================  ======================
    21     2008.520 / 34.14145     2200.391 / 30.62235
    41     2008.574 / 34.14120     2197.896 / 30.62700
    161    2008.591 / 34.14118     2198.649 / 30.62546
    641    2008.600 / 34.14118     2198.658 / 30.62538
    =====  ======================  ======================

    The default 161 nodes solve in about 0.5 s of IPOPT time (1.5 s with the NLP set-up).
    """
    name = "Betts maximum crossrange"
    if heating_limit is not None:
        name += f", q <= {heating_limit:g} Btu/ft^2/s"
    problem = _Problem("crossrange", vehicle or shuttle_orbiter(),
                       atmosphere or betts_exponential(), planet or betts_earth(),
                       endpoints or EntryEndpoints(), heating_limit, load_factor_limit,
                       max_iter, tol, samples_per_interval, name)
    return _solve(problem, n_nodes, initial_guess)


def min_heat_load_entry(
    heating_limit: float | None = None,
    n_nodes: int | Sequence[int] = 161,
    *,
    load_factor_limit: float | None = 2.5,
    endpoints: EntryEndpoints | None = None,
    vehicle: Vehicle | None = None,
    atmosphere: ExponentialAtmosphere | None = None,
    planet: Planet | None = None,
    initial_guess: EntryProfile | None = None,
    max_iter: int = 1000,
    tol: float = 1e-8,
    samples_per_interval: int = 10,
) -> EntryProfile:
    """Minimum total heat load ``int q dt`` between Betts' end conditions.

    Stands for the "minimum thermal-protection weight" nominal (the insulation mass grows
    with the heat soaked in). The end conditions are Betts' (final time, longitude,
    latitude and heading free: no crossrange is asked for). Left to Betts' bounds alone the
    optimum is a dive at ``alpha`` = 90 deg, where the fits are extrapolated far beyond any
    flown attitude (``C_D`` = 4.6), pulling about 8 g; hence the defaults bound the load
    factor to the Orbiter's 2.5 g design limit and ``alpha`` to [0, 45] deg (the flown
    range; the entry schedule never exceeds 40 deg).

    Parameters
    ----------
    heating_limit : float or None
        Optional upper bound of the heat rate (Btu/ft^2/s).
    n_nodes : int or sequence of int
        As in :func:`betts_max_crossrange`.
    load_factor_limit : float or None
        Upper bound of ``sqrt(L^2 + D^2) / (m g0)`` (-), default 2.5; ``None``: no limit.
    endpoints : EntryEndpoints, optional
        Default Betts' end conditions with ``alpha_bounds`` = (0, 45) deg.
    vehicle, atmosphere, planet, initial_guess, max_iter, tol, samples_per_interval
        As in :func:`betts_max_crossrange`.

    Returns
    -------
    EntryProfile
        As in :func:`betts_max_crossrange`; ``meta["heat_load"]`` (J/m^2) is the optimum.

    Raises
    ------
    ValueError
        For bad inputs.
    RuntimeError
        If IPOPT does not converge.
    """
    ends = endpoints or EntryEndpoints(alpha_bounds=(0.0, float(np.deg2rad(45.0))))
    problem = _Problem("heat_load", vehicle or shuttle_orbiter(),
                       atmosphere or betts_exponential(), planet or betts_earth(), ends,
                       heating_limit, load_factor_limit, max_iter, tol, samples_per_interval,
                       "minimum heat load entry")
    return _solve(problem, n_nodes, initial_guess)
