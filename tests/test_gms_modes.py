"""Clock tracking, mode labels and turning points of order-n and vector GMS."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from controllers.gms import find_turning_points, label_modes, solve_linear

S = np.array([[1.0, 0.2, -0.1, 0.3], [0.1, 1.0, 0.25, -0.2], [-0.3, 0.1, 1.0, 0.15],
              [0.2, -0.25, 0.1, 1.0]])
S_INV = np.linalg.inv(S)

# Aircraft-like small-perturbation matrices (U0 = 500 ft/s, g = 32.2 ft/s^2).
# Longitudinal (u [ft/s], alpha, q, theta): X_u, X_alpha, -g; Z_u/U0, Z_alpha/U0, 1;
# M_alpha, M_q; theta' = q.
LONGITUDINAL = np.array([[-0.01, 20.0, 0.0, -32.2], [-0.0002, -1.0, 1.0, 0.0],
                         [0.0, -5.0, -1.5, 0.0], [0.0, 0.0, 1.0, 0.0]])
# Lateral (beta, p, r, phi): Y_beta, -1, g/U0; L_beta, L_p, L_r; N_beta, N_p, N_r; phi' = p.
LATERAL = np.array([[-0.15, 0.0, -1.0, 0.064], [-8.0, -2.5, 0.6, 0.0],
                    [3.0, -0.05, -0.3, 0.0], [0.0, 1.0, 0.0, 0.0]])


def block_system(t, first, second):
    """S diag(first, second) S^-1 with 2x2 blocks (constant or per grid point)."""
    blk = np.zeros((t.size, 4, 4))
    blk[:, :2, :2], blk[:, 2:, 2:] = first, second
    return S @ blk @ S_INV


def test_aircraft_mode_labels():
    k = np.linalg.eigvals(LONGITUDINAL)  # -1.25 +- 2.22i, -0.0045 +- 0.070i
    labels, note = label_modes(k, "longitudinal")
    assert note == ""
    for j in range(4):
        assert labels[j] == ("short period" if abs(k[j]) > 1.0 else "phugoid")
    k = np.linalg.eigvals(LATERAL)  # -2.60, -0.175 +- 1.80i, -0.0045
    labels, note = label_modes(k, "lateral")
    assert note == ""
    names = {round(float(k[j].real), 3): labels[j] for j in range(4)}
    assert names == {-2.596: "roll", -0.175: "dutch roll", -0.005: "spiral"}
    # Through the solver: one label per eigenvalue, modes summed over conjugate members.
    t = np.linspace(0.0, 5.0, 101)
    sol = solve_linear(t, A=np.repeat(LATERAL[None], t.size, axis=0),
                       x0=[0.01, 0.0, 0.0, 0.0], system="lateral")
    assert set(sol.modes) == {"roll", "dutch roll", "spiral"}
    total = sum(sol.mode(m) for m in sol.modes)
    np.testing.assert_allclose(total, sol.total, atol=1e-15)
    assert sol.mode_valid("dutch roll").all()
    with pytest.raises(ValueError, match="no mode labelled 'phugoid'"):
        sol.mode("phugoid")


def test_label_rules_and_fallbacks():
    # Two lateral pairs: roll and spiral coalesced into a "roll-spiral" pair.
    k = np.array([-0.2 + 1.8j, -0.2 - 1.8j, -0.5 + 0.3j, -0.5 - 0.3j])
    assert label_modes(k, "lateral")[0] == ("dutch roll",) * 2 + ("roll-spiral",) * 2
    # Phugoid past its turning point (two real roots) is still the slow pair.
    k = np.array([-1.0 + 2.0j, -1.0 - 2.0j, -0.08, 0.02])
    assert label_modes(k, "longitudinal")[0] == ("short period",) * 2 + ("phugoid",) * 2
    # Generic: units by decreasing |k|, a pair shares its label.
    assert label_modes(np.array([-0.1, 1j, -1j]))[0] == ("mode 1", "mode 0", "mode 0")
    # Ambiguous or impossible cases fall back to generic labels, with the reason.
    labels, note = label_modes(np.array([-0.1, -3.0, 1j, -1j]), "longitudinal")
    assert labels[2] == labels[3] == "mode 1" and "straddles" in note
    labels, note = label_modes(np.array([-0.1, -3.0, -1.0, -2.0]), "lateral")
    assert labels[1] == "mode 0" and "oscillatory pair" in note
    assert "need 4 clocks" in label_modes(np.array([1j, -1j]), "lateral")[1]
    with pytest.raises(ValueError, match="system must be one of"):
        label_modes(np.array([1j, -1j]), "vertical")


def test_phugoid_turns_non_oscillatory():
    # Phugoid block [[-0.02, 1], [-q, -0.02]]: eigenvalues -0.02 +- i sqrt(q), q = 0.01
    # (1 - t/ts): the pair discriminant D = -4 q is linear, so interpolation finds ts exactly.
    ts = 37.33
    t = np.linspace(0.0, 60.0, 601)
    ph = np.zeros((t.size, 2, 2))
    ph[:, 0, 0] = ph[:, 1, 1] = -0.02
    ph[:, 0, 1], ph[:, 1, 0] = 1.0, -0.01 * (1 - t / ts)
    sp = np.array([[-0.5, 2.5], [-2.5, -0.5]])
    x0 = np.array([1.0, 0.5, -0.3, 0.2])
    sol = solve_linear(t, A=block_system(t, sp, ph), x0=x0, system="longitudinal")
    (tp,) = sol.turning_points
    assert tp.kind == "oscillatory->real" and tp.modes == ("phugoid",)
    assert abs(tp.time - ts) < 1e-9  # within the grid spacing 0.1 by far
    assert {sol.labels[j] for j in tp.clocks} == {"phugoid"}
    after = t >= ts
    assert np.isnan(sol.mode("phugoid")[after]).all()
    assert np.isfinite(sol.mode("phugoid")[~after]).all()
    assert np.isfinite(sol.mode("short period")).all() and sol.mode_valid("short period").all()
    assert np.isnan(sol.total[after]).all() and np.isfinite(sol.total[~after]).all()
    assert any("phugoid" in w and "NaN from t=37.4" in w for w in sol.warnings)
    # The validity mask ends before the turning point (slowness reaches rho_max), and there
    # the total matches solve_ivp (measured 2.1e-2 of the max: phugoid slowness up to 0.125).
    valid = sol.valid
    assert valid[0] and not valid[after].any() and np.all(np.diff(valid.astype(int)) <= 0)
    end = t[valid][-1]
    assert 15.0 < end < ts

    def rhs(s, y):
        blk = np.zeros((4, 4))
        blk[:2, :2] = sp
        blk[2:, 2:] = [[-0.02, 1.0], [-0.01 * (1 - s / ts), -0.02]]
        return S @ blk @ S_INV @ y

    ref = solve_ivp(rhs, (0.0, end), x0, method="DOP853", rtol=1e-12, atol=1e-14,
                    t_eval=t[valid])
    err = np.linalg.norm(sol.total[valid] - ref.y.T, axis=1).max()
    assert err < 0.05 * np.linalg.norm(ref.y, axis=0).max()


def test_roll_spiral_two_turning_points():
    # Roll-spiral block [[-1, 1], [d, -1]]: eigenvalues -1 +- sqrt(d), d quadratic with zeros
    # t1, t2: roll -1.95 and spiral -0.05 coalesce at t1 into an oscillatory pair and split
    # again at t2. D = 4 d: linear interpolation error <= h^2 |D''| / (8 |D'|) ~ 1e-4.
    t1, t2 = 20.07, 41.33
    t = np.linspace(0.0, 60.0, 601)
    d = 0.9025 * (t - t1) * (t - t2) / (t1 * t2)
    rs = np.zeros((t.size, 2, 2))
    rs[:, 0, 0] = rs[:, 1, 1] = -1.0
    rs[:, 0, 1], rs[:, 1, 0] = 1.0, d
    dr = np.array([[-0.15, 1.5], [-1.5, -0.15]])
    sol = solve_linear(t, A=block_system(t, dr, rs), x0=[1.0, 0.5, -0.3, 0.2],
                       system="lateral")
    first, second = sol.turning_points
    h = t[1] - t[0]
    assert first.kind == "real->oscillatory" and abs(first.time - t1) < h
    assert second.kind == "oscillatory->real" and abs(second.time - t2) < h
    assert abs(first.time - t1) < 1e-3 and abs(second.time - t2) < 1e-3
    assert first.modes == second.modes == ("roll", "spiral")
    assert np.isnan(sol.mode("roll")[t >= t1]).all() and np.isnan(sol.mode("spiral")[t >= t1]).all()
    assert np.isfinite(sol.mode("roll")[t < t1]).all()
    assert np.isfinite(sol.mode("dutch roll")).all()
    text = " | ".join(sol.warnings)
    assert "real->oscillatory) of roll / spiral" in text
    assert "after an earlier turning point" in text
    assert "coalesce into a roll-spiral oscillation" in text


def test_real_clocks_coalescing_without_change():
    # P = (k + 1)^2 - s^2, s = t - tc: two real clocks meet at tc and part again, real on both
    # sides (D = 4 s^2 >= 0 touches zero): a "coalescence", found at the parabola's vertex.
    tc = 3.37
    t = np.linspace(0.0, 6.0, 61)
    w = np.array([np.ones_like(t), 2.0 + 0 * t, 1.0 - (t - tc) ** 2])
    sol = solve_linear(t, coefficients=w, x0=[1.0, 0.0])
    (tp,) = sol.turning_points
    assert tp.kind == "coalescence" and abs(tp.time - tc) < 1e-9 and tp.clocks == (0, 1)
    assert np.isnan(sol.total[t >= tc]).all() and np.isfinite(sol.total[t < tc]).all()
    assert not sol.valid[t >= tc].any()


def test_turning_points_of_a_given_clock_set():
    # Directly: a conjugate pair whose imaginary part closes like sqrt(1 - t) and opens again
    # as real roots, and a near miss of two real clocks that is below / above the tolerance.
    t = np.linspace(0.0, 2.0, 201)
    q = 1.0 - t  # the discriminant, not the imaginary part, is interpolated
    root = np.sqrt(np.abs(q))
    pair = np.where(q > 0, 1j * root, root)
    clocks = np.stack([-1.0 + pair, -1.0 - pair, -5.0 + 0 * t], axis=1)
    (tp,) = find_turning_points(t, clocks, ("a", "a", "b"))
    assert tp.kind == "oscillatory->real" and abs(tp.time - 1.0) < 1e-12 and tp.index == 100
    gap = 1e-4 + (t - 1.234) ** 2
    clocks = np.stack([-2.0 + gap, -2.0 - gap], axis=1)
    (tp,) = find_turning_points(t, clocks, ("x", "y"))
    assert tp.kind == "coalescence" and abs(tp.time - 1.234) < 0.1 * (t[1] - t[0])
    assert find_turning_points(t, clocks, ("x", "y"), coalescence_tol=1e-5) == ()
