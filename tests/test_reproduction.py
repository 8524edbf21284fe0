"""The paper's comparisons on the Shuttle entry: GMS-total against the numerical solution."""

import numpy as np
import pytest

from controllers.reproduction import shuttle_gms_study, slow_start
from controllers.reproduction_figures import plot_shuttle_study
from hypergym.models import reentry_pitch
from hypergym.trajectories import shuttle_entry


@pytest.fixture(scope="module")
def study():
    return shuttle_gms_study(reentry_pitch(shuttle_entry()))


def test_starts_where_the_variation_is_slow(study):
    # the slowness is ~3 at 400,000 ft (the density changes faster than alpha turns)
    assert 60e3 < study.meta["start_altitude_m"] < 85e3
    assert study.cycles > 50


@pytest.mark.parametrize("case", ["sine-like", "cosine-like", "forced"])
def test_gms_total_beats_fast_beats_frozen(study, case):
    e = study.cases[case].errors
    # measured 4.5e-3 (homogeneous) and 1.9e-3 (forced): the accumulated error control
    # F reaches 2e-2 over the profile, so an error of a few 1e-3 is the first-order size
    assert e["total"] < 1e-2
    assert e["total"] < e["fast"] / 5 < e["frozen"] / 5


@pytest.mark.parametrize("case", ["sine-like", "cosine-like"])
def test_bound_holds_and_is_sharp(study, case):
    c = study.cases[case]
    lo, hi = c.bound_ratio
    assert lo > 1.0
    assert hi < 20.0  # measured 12.9 (sine-like) and 6.5 (cosine-like)
    assert c.valid_fraction == pytest.approx(1.0)
    # pointwise, wherever the envelope is above the reference's absolute accuracy
    err = np.abs(c.gms.total - c.numerical)
    env = np.maximum.accumulate(np.abs(c.numerical)[::-1])[::-1]
    ok = c.gms.valid & (env > 1e-6 * env[0])
    assert np.all(c.gms.error_bound[ok] >= err[ok])


def test_figures_written(study, tmp_path):
    files = plot_shuttle_study(study, tmp_path, "t")
    assert len(files) == 6 and all(f.stat().st_size > 5000 for f in files)


def test_slow_start_index(study):
    m = reentry_pitch(shuttle_entry(n_samples=1001))
    assert 0 < slow_start(m) < m.xi.size // 2
    with pytest.raises(ValueError, match="never stays below"):
        slow_start(m, rho_max=1e-9)
