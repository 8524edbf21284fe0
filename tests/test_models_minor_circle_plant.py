"""The minor-circle plants: the loops of the LTV model, and their ZOH against solve_ivp."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hypergym.models.discretize import EpisodeGrid, zoh
from hypergym.models.minor_circle import minor_circle_ltv
from hypergym.models.minor_circle_plant import minor_circle_plant
from hypergym.trajectories import cached_profile


@pytest.fixture(scope="module")
def ltv():
    return minor_circle_ltv(cached_profile(0.5, 1e-3, None))


@pytest.mark.parametrize("loop", ["long", "lat"])
def test_ltv_zoh_matches_solve_ivp_to_second_order(ltv, loop):
    """Stepping the midpoint ZOH along the minor circle against an accurate LTV solution with
    the same held input: the error is the coefficient variation within a step, O(dt^2)."""
    T = 10.0
    x0 = np.array([1.0, 0.01, 0.005, 0.01]) if loop == "long" else np.array(
        [0.01, 0.01, 0.005, 0.01])
    scale = np.array([0.01, 1.0, 1.0, 1.0]) if loop == "long" else np.ones(4)  # m/s vs rad
    errors = []
    for dt in (0.2, 0.1):
        n = round(T / dt)
        tm = dt * (np.arange(n) + 0.5)
        A, B = ltv.matrices(tm, loop)
        u = 0.01 * np.sin(0.3 * dt * np.arange(n))  # held on the first input of the loop
        Phi, Gamma = zoh(A, B[:, :, 1:2] if loop == "long" else B[:, :, :1], dt)
        x = x0.copy()
        for k in range(n):
            x = Phi[k] @ x + Gamma[k][:, 0] * u[k]

        def rhs(t, y, dt=dt, u=u, n=n):
            Ak, Bk = ltv.matrices(t, loop)
            k = min(int(t / dt), n - 1)
            return Ak @ y + Bk[:, 1 if loop == "long" else 0] * u[k]

        ref = x0.copy()
        for k in range(n):  # integrate step by step so the held input is exact
            ref = solve_ivp(rhs, (k * dt, (k + 1) * dt), ref, rtol=1e-11, atol=1e-14).y[:, -1]
        errors.append(np.linalg.norm((x - ref) * scale) / np.linalg.norm(ref * scale))
    assert errors[1] < 1e-4
    # halving dt divides the error by about 4 (3 to 5 allows for the higher-order terms)
    assert 3.0 < errors[0] / errors[1] < 5.0


def test_nominal_plant_is_the_linearisation_of_minor_circle_ltv(ltv):
    """The lateral plant's nominal ``A`` and ``B`` at the step midpoints (the env's default
    grid) are those of :meth:`MinorCircleLTV.matrices`."""
    profile = cached_profile(0.5, 1e-3, None)
    grid = EpisodeGrid.span(float(profile.t[0]), float(profile.t[-1]), 0.05)
    plant = minor_circle_plant(profile, "lat", False, grid)
    k = np.arange(5)
    A0, B0, E0 = plant.system(k, plant.nominal_scales, False)
    assert E0 is None
    A1, B1 = ltv.matrices(grid.midpoints(k), "lat")
    np.testing.assert_allclose(A0, A1, rtol=1e-9, atol=1e-12 * np.abs(A1).max())
    np.testing.assert_allclose(B0, B1, rtol=1e-9, atol=1e-12 * np.abs(B1).max())


@pytest.mark.parametrize(("loop", "thrust"), [("long", True), ("lat", False),
                                              ("coupled", False)])
def test_plant_system_is_the_parts_model_at_the_step_midpoints(ltv, loop, thrust):
    """The cached midpoint parts and their combination give, bit for bit, the full model's
    matrices at the midpoints with the loop's rows and columns picked out."""
    profile = cached_profile(0.5, 1e-3, None)
    plant = minor_circle_plant(profile, loop, thrust, EpisodeGrid.span(0.0, 50.0, 0.1))
    k = np.array([0, 7, 123, plant.grid.n_steps - 1])
    scales = (np.array([1.0, 1.1, 0.9, 1.2]), 0.95, 1.05, np.array([1.0, 1.0, 0.8, 1.3]), 0.9)
    A, B, E = plant.system(k, scales, True)
    keys = ("density", "force", "moment", "inertia", "control")
    A_ref, B_ref, E_ref = plant.parts.system(plant.grid.midpoints(k), "full",
                                             **dict(zip(keys, scales, strict=True)))
    rows = list(plant.loop.rows)
    assert np.array_equal(A, A_ref[:, rows][:, :, rows])
    assert np.array_equal(B, B_ref[:, rows][:, :, list(plant.input_columns)])
    assert np.array_equal(E, E_ref[:, rows][:, :, list(plant.loop.gusts)])
