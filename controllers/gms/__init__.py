r"""Generalized multiple scales (GMS) analysis of slowly varying linear systems.

Second-order equations :math:`y'' + \omega_1(x) y' + \omega_0(x) y = f(x)` (theory.md
section 2): clocks, fast and slow x fast solutions, Olver-type error bounds, turning points and
forced response, all by vectorised quadrature on a grid (no ODE integration). The lean path
(:func:`propagate`, :func:`propagate_batch` for stacks of profiles) returns only the total;
``slow="second"`` / ``order=2`` add the second-order correction.

>>> import numpy as np
>>> from controllers.gms import solve_second_order, sine_like
>>> x = np.linspace(0.0, 2.0, 2001)
>>> w1, w0 = np.zeros_like(x), 400.0 * np.exp(x)
>>> sol = solve_second_order(x, w1, w0, *sine_like(x, w1, w0))
>>> bool(sol.valid.all()), sol.warnings
(True, ())
"""

from controllers.gms.batched import propagate_batch
from controllers.gms.bounds import error_control, error_control_density, slowness, validity
from controllers.gms.clock import (
    clock,
    discriminant,
    gms_slow_factor,
    liouville_invariant,
)
from controllers.gms.forced import cumulative_exp_integral, particular_solution, resonance_measure
from controllers.gms.higher_order import GMSLinearSolution, solve_linear
from controllers.gms.initial_conditions import cosine_like, sine_like
from controllers.gms.lean import Differentiable, propagate
from controllers.gms.modes import TurningPoint, find_turning_points, label_modes
from controllers.gms.second_order import GMSSolution, solve_second_order
from controllers.gms.sensitivity import (
    GMSSensitivity,
    gms_sensitivity,
    initial_condition_derivatives,
)
from controllers.gms.stability import (
    AmplitudeCriterion,
    SteepEntryStability,
    amplitude_criterion,
    modal_growth,
    steep_entry_stability,
)
from controllers.gms.tracking import track_branches
from controllers.gms.transfer import GMSTransferFunction, dominant_tf, series_frequency_response
from controllers.gms.turning_points import first_sign_change, locate_sign_changes
from controllers.gms.vector import eigensystem

__all__ = [
    "AmplitudeCriterion",
    "Differentiable",
    "GMSLinearSolution",
    "GMSSensitivity",
    "GMSSolution",
    "GMSTransferFunction",
    "SteepEntryStability",
    "TurningPoint",
    "amplitude_criterion",
    "clock",
    "cosine_like",
    "cumulative_exp_integral",
    "discriminant",
    "dominant_tf",
    "eigensystem",
    "error_control",
    "error_control_density",
    "find_turning_points",
    "first_sign_change",
    "gms_sensitivity",
    "gms_slow_factor",
    "initial_condition_derivatives",
    "label_modes",
    "liouville_invariant",
    "locate_sign_changes",
    "modal_growth",
    "particular_solution",
    "propagate",
    "propagate_batch",
    "resonance_measure",
    "series_frequency_response",
    "sine_like",
    "slowness",
    "solve_linear",
    "solve_second_order",
    "steep_entry_stability",
    "track_branches",
    "validity",
]
