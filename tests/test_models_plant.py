"""Every plant implements the plant protocol consistently: names, units and matrix shapes."""

from __future__ import annotations

import numpy as np
import pytest

from hypergym.envs.reentry_pitch import default_profile
from hypergym.models import (
    EpisodeGrid,
    LTVPlant,
    minor_circle_plant,
    pitch_plant,
    reentry_pitch,
)
from hypergym.trajectories import cached_profile


def _pitch():
    p = default_profile()
    return pitch_plant(p, EpisodeGrid.span(300.0, float(p.t[-1]), 0.5))


def _mc(loop, thrust):
    p = cached_profile(0.5, 1e-2, None)
    return minor_circle_plant(p, loop, thrust, EpisodeGrid.span(float(p.t[0]), float(p.t[-1]),
                                                                0.05))


PLANTS = {"pitch": _pitch, "mc-long": lambda: _mc("long", False),
          "mc-long-thrust": lambda: _mc("long", True), "mc-lat": lambda: _mc("lat", False),
          "mc-coupled-thrust": lambda: _mc("coupled", True)}


@pytest.mark.parametrize("name", PLANTS)
def test_plant_follows_the_protocol(name):
    plant = PLANTS[name]()
    assert isinstance(plant, LTVPlant)
    n, m, g = len(plant.states), len(plant.inputs), len(plant.gusts)
    assert all(s.unit for s in (*plant.states, *plant.inputs, *plant.gusts))
    k = np.array([0, 7, plant.grid.n_steps - 1])
    A, B, E = plant.system(k, plant.nominal_scales, True)
    assert A.shape == (3, n, n) and B.shape == (3, n, m) and E.shape == (3, n, g)
    assert plant.system(k, plant.nominal_scales, False)[2] is None
    assert np.all(np.isfinite(A)) and np.all(np.isfinite(B)) and np.all(np.isfinite(E))
    assert plant.schedule.shape == (plant.grid.n_steps + 1, len(plant.schedule_names))
    assert plant.gust_divisors.shape == (plant.grid.n_steps + 1, g)
    assert len(plant.gust_channels) == g
    assert set(plant.gust_channels) <= set(plant.dryden_channels)
    assert len(plant.nominal_scales) == len(plant.scale_keys)
    assert all(key.endswith("_scale") for key in plant.scale_keys)
    V, h = plant.flight_condition(plant.grid.boundaries[:3])
    assert V.shape == h.shape == (3,) and np.all(V > 0) and np.all(h > 0)


def test_pitch_plant_matrices_are_the_pitch_model_at_the_step_midpoints():
    plant = _pitch()
    model = reentry_pitch(plant.profile)
    k = np.arange(0, plant.grid.n_steps, 97)
    tm = plant.grid.boundaries[k] + 0.5 * plant.grid.dt
    A, B, _ = plant.system(k, plant.nominal_scales, False)
    # the parts are differences of model evaluations: equal to rounding of the largest part
    np.testing.assert_allclose(A, model.A(tm), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(B, model.B(tm), rtol=1e-12, atol=1e-15)


def test_scaled_plant_is_the_model_of_the_scaled_vehicle():
    plant = _pitch()
    k = np.arange(0, plant.grid.n_steps, 113)
    tm = plant.grid.boundaries[k] + 0.5 * plant.grid.dt
    veh = plant.profile.vehicle
    scales = (1.0, 1.0, 1.3, 0.5, 1.1, 1.0)
    model = reentry_pitch(plant.profile, C_m_alpha=1.3 * veh.C_m_alpha.value,
                          C_m_q=0.5 * veh.C_m_q.value, C_m_delta_e=1.1 * veh.C_m_delta_e.value)
    A, B, _ = plant.system(k, scales, False)
    np.testing.assert_allclose(A, model.A(tm), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(B, model.B(tm), rtol=1e-12, atol=1e-15)
