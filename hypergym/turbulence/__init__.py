r"""Dryden turbulence (MIL-F-8785C / MIL-HDBK-1797): altitude rules, forming filters, generator.

The Dryden model treats turbulence as a stationary, homogeneous, frozen random field flown
through at the true airspeed ``V``. Its one-sided spatial spectra (spatial frequency
``Omega = omega / V`` in rad/m) are

.. math::

    \Phi_u(\Omega) = \sigma_u^2 \frac{2 L_u}{\pi} \frac{1}{1 + (L_u \Omega)^2}, \qquad
    \Phi_{v,w}(\Omega) = \sigma^2 \frac{L}{\pi}
        \frac{1 + 3 (L \Omega)^2}{(1 + (L \Omega)^2)^2}.

Every formula is dimensionally homogeneous and is evaluated in SI units (m, m/s, rad/s, s); only
the empirical altitude rules (:func:`scale_lengths`, :func:`intensities`) are stated by the
standard in feet and knots, and are converted here, once.

Each concept has a module of its own (below); every name is importable from
:mod:`hypergym.turbulence` itself.

Modules
-------
altitude
    The altitude rules of MIL-F-8785C 3.7: scale lengths (:func:`scale_lengths`, m) and rms
    intensities (:func:`intensities`, m/s) by severity.
filters
    The forming filters (:func:`forming_filters`) and their one state-space realisation
    (:func:`forming_state_space`), with the noise convention.
discretise
    The exact discrete equivalent of a system driven by white noise (:func:`van_loan`,
    :func:`discretise_group`).
generator
    The flight condition (:class:`DrydenTurbulence`) and the batched sampler
    (:class:`DrydenGenerator`).

References
----------
.. [1] MIL-F-8785C, *Military Specification: Flying Qualities of Piloted Airplanes*,
   5 November 1980, section 3.7 and figure 7.
.. [2] MIL-HDBK-1797, *Flying Qualities of Piloted Aircraft*, 19 December 1997, appendix A
   (atmospheric disturbance models).
.. [3] C. F. Van Loan, "Computing integrals involving the matrix exponential", IEEE Trans.
   Automatic Control 23(3), 395-404, 1978.
"""

from hypergym.turbulence.altitude import (
    EXCEEDANCE_PROBABILITY,
    KNOT,
    POE_ALTITUDES_FT,
    POE_SIGMA_FPS,
    SEVERITIES,
    W20_KT,
    Severity,
    high_altitude_intensity,
    intensities,
    scale_lengths,
)
from hypergym.turbulence.discretise import discretise_group, van_loan
from hypergym.turbulence.filters import N_STATES as N_STATES
from hypergym.turbulence.filters import forming_filters, forming_state_space
from hypergym.turbulence.generator import CHANNELS, DrydenGenerator, DrydenTurbulence

__all__ = [
    "CHANNELS",
    "EXCEEDANCE_PROBABILITY",
    "KNOT",
    "POE_ALTITUDES_FT",
    "POE_SIGMA_FPS",
    "SEVERITIES",
    "W20_KT",
    "DrydenGenerator",
    "DrydenTurbulence",
    "Severity",
    "discretise_group",
    "forming_filters",
    "forming_state_space",
    "high_altitude_intensity",
    "intensities",
    "scale_lengths",
    "van_loan",
]
