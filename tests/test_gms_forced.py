"""Filon-type Duhamel quadrature, variation of parameters and the resonance measure."""

import numpy as np
import pytest
from scipy import special
from scipy.linalg import expm

from controllers.gms import cumulative_exp_integral, particular_solution, resonance_measure
from controllers.gms.clock import derivative


@pytest.mark.parametrize("rotation", [1e-3, 0.05, 0.5, 3.0])  # phase turned per cell (rad)
def test_exp_integral_exact_for_linear_amplitude_and_phase(rotation):
    # On either side of the series/closed-form switch (|dphi| = 0.1) and far beyond it.
    x = np.linspace(0.0, 2.0, 21)
    w = rotation / (x[1] - x[0])
    p = 1.5 - 0.7 * x
    mu = -0.2 + 1j * w
    got = cumulative_exp_integral(x, p, mu * x)
    # int (a + b t) e^{mu t} dt = e^{mu t} [(a + b t)/mu - b/mu^2]
    anti = np.exp(mu * x) * ((1.5 - 0.7 * x) / mu + 0.7 / mu**2)
    assert np.allclose(got, anti - anti[0], rtol=0, atol=1e-14 * np.max(np.abs(anti)))


def test_exp_integral_second_order_for_curved_phase():
    # int_0^1 e^{i a x^2} dx = sqrt(pi/(2a)) [C(s) + i S(s)], s = sqrt(2a/pi) (Fresnel).
    a = 40.0
    s_arg = np.sqrt(2 * a / np.pi)
    fs, fc = special.fresnel(s_arg)
    exact = np.sqrt(np.pi / (2 * a)) * (fc + 1j * fs)

    def err(n):
        x = np.linspace(0.0, 1.0, n)
        return abs(cumulative_exp_integral(x, np.ones(n), 1j * a * x**2)[-1] - exact)

    # The exponent is interpolated linearly per cell: error O(h^2), ratio 4 per halving,
    # although a cycle has only ~8 cells at x = 1 on the coarse grid.
    assert err(101) / err(201) == pytest.approx(4.0, rel=0.1)
    assert err(201) / err(401) == pytest.approx(4.0, rel=0.1)


def test_particular_solution_constant_coefficients():
    # y'' + w1 y' + w0 y = cos(nu x), y(0) = y'(0) = 0, on the exact pair e^{(-w1/2 +- i b) x}.
    w1, w0, nu = 0.4, 9.0, 1.7
    beta = np.sqrt(w0 - w1**2 / 4)
    a = np.array([[0.0, 1.0], [-w0, -w1]])
    h_cell = []
    for n in (2001, 4001):
        x = np.linspace(0.0, 20.0, n)
        one = np.ones_like(x)
        yp = particular_solution(
            x, np.cos(nu * x), one, -w1 / 2 * x, 1j * beta * x, 1j * beta * one
        )
        g = 1.0 / (w0 - nu**2 + 1j * nu * w1)  # steady state Re(g e^{i nu x})
        ss = (g * np.exp(1j * nu * x)).real
        dss0 = (1j * nu * g).real
        hom = (expm(a[None] * x[:, None, None]) @ np.array([-ss[0], -dss0]))[:, 0]
        h_cell.append(np.max(np.abs(yp - (ss + hom))))
    # Filon: exact exponent, linear interpolation of cos(nu x): O(h^2) -> ratio 4.
    assert h_cell[0] / h_cell[1] == pytest.approx(4.0, rel=0.1)
    assert h_cell[0] <= (20.0 / 2000) ** 2 * nu**2 / 8 * 20.0  # h^2 f''/8 over the span


@pytest.mark.parametrize("delta", [0.02, 0.1, 0.4])
def test_resonance_measure_is_the_relative_detuning(delta):
    # omega1 = 0, f = cos(nu x), k = i beta: the ratio is |beta^2 - nu^2|/(beta^2 + nu^2)
    # exactly, ~ |delta| for nu = beta (1 + delta).
    x = np.linspace(0.0, 40.0, 8001)
    beta = 2.0
    nu = beta * (1 + delta)
    f = np.cos(nu * x)
    df, d2f = -nu * np.sin(nu * x), -(nu**2) * np.cos(nu * x)
    w1, w0 = np.zeros_like(x), np.full_like(x, beta**2)
    k = np.full(x.size, 1j * beta)
    r = resonance_measure(x, f, df, d2f, w1, w0, k)
    assert np.allclose(r, abs(beta**2 - nu**2) / (beta**2 + nu**2), rtol=1e-12)
    # With sampled derivatives (what the solver does) the same to O(h^2).
    r2 = resonance_measure(x, f, derivative(f, x), derivative(derivative(f, x), x), w1, w0, k)
    assert np.allclose(r2[100:-100], r[100:-100], rtol=0, atol=1e-3)
