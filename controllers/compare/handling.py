r"""A frozen-time handling-qualities band: a yardstick that no design of the comparison set.

The envelope specification of the comparison is the one the GMS designs are built to meet. This
module gives a criterion none of them was designed to: the share of an episode in which the
*frozen-time* closed loop meets handling-qualities limits borrowed from MIL-F-8785C, Level 1,
Category B (the non-terminal flight phases, which entry and cruise are). Those limits were
written for piloted aircraft and are used here as a designer-neutral band, not as a claim about
piloted handling.

At :data:`SAMPLES` steps spread evenly over the episode, the controller is linearised where it
acted: its command's derivative with respect to each state, by central differences of
:data:`OBS_STEP` in the observation's units around the observation it saw (exact for a gain
schedule or the TV-LQR, the local gain of a learned policy; zero where the command saturates).
With the episode's own plant (its drawn scale factors), the frozen closed loop at step ``k`` is

.. math:: A_{cl}(t_k) = A(t_k) + B(t_k)\, \mathrm{diag}(u_{max})\, \partial a / \partial x ,

and its eigenvalues are split into modes by the loop's states:

* pitch ``(d_alpha, d_q)``: the short-period pair;
* longitudinal ``(du, d_alpha, dq, d_theta)``: the short period (the pair of larger modulus)
  and the phugoid;
* lateral ``(d_beta, dp, dr, d_phi)``: conjugates stay together, and of the two pairs the one
  whose eigenvectors carry more sideslip against bank is the Dutch roll, the other the
  roll/spiral pair.

A pair :math:`s_1, s_2` has :math:`\omega_n^2 = s_1 s_2` and :math:`2 \zeta \omega_n =
-(s_1 + s_2)` (over-damped pairs included; a pair with a root on each side of zero is outside
every band). The band (Level 1, Category B):

* short period: :math:`0.30 \le \zeta \le 2.0`, and the control anticipation parameter
  :math:`\omega_n^2 / (n/\alpha)` between 0.085 and 3.6 per g per s^2, with
  :math:`n/\alpha = V Z_\alpha / g` from the frozen ``alpha`` row
  (:math:`Z_\alpha = -A_{\alpha\alpha}`);
* phugoid: :math:`\zeta \ge 0.04`;
* Dutch roll: :math:`\zeta \ge 0.08`, :math:`\zeta\omega_n \ge 0.15` rad/s and
  :math:`\omega_n \ge 0.4` rad/s;
* roll/spiral: as real roots, a roll-mode time constant of at most 1.4 s and a spiral that
  is stable or doubles in no less than 20 s; as a coupled oscillation,
  :math:`\zeta\omega_n \ge 0.5` rad/s.

``hq_share`` is the share of the samples inside every limit, ``hq_damping_share`` the share
inside the damping limits only (the short-period and Dutch-roll frequency limits dropped), so
a reader can see which limit binds.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from controllers.compare.metrics import HQ_KEYS, EpisodeRecord
from controllers.joint_feedback import JointFeedback
from controllers.protocol import Controller

__all__ = ["OBS_STEP", "SAMPLES", "band", "episode_gains", "group_gains", "handling_metrics",
           "local_gains", "pair_damping", "sample_steps"]

FloatArray = NDArray[np.float64]
SAMPLES = 200
"""Steps of an episode at which the frozen closed loop is checked (a share has a resolution of
0.5 %)."""
OBS_STEP = 1e-2
"""Half-width of the central differences of the command, in observation units (deg, deg/s,
m/s): small against the upsets (about 1 deg), large against the float32 rounding of the
commands."""
G0 = 9.80665
"""Standard gravity (m/s^2), for ``n/alpha`` in g per rad."""

PITCH = ("d_alpha", "d_q")
LONG = ("du", "d_alpha", "dq", "d_theta")
LAT = ("d_beta", "dp", "dr", "d_phi")


def sample_steps(n_steps: int, samples: int = SAMPLES) -> NDArray[np.intp]:
    """``samples`` step indices spread evenly over ``0 .. n_steps - 1`` (repeats if short)."""
    if n_steps < 1:
        raise ValueError(f"n_steps={n_steps!r} must be at least 1")
    return np.rint(np.linspace(0.0, n_steps - 1, samples)).astype(np.intp)


def local_gains(controller: Controller, obs: FloatArray, t: Any, to_obs: FloatArray
                ) -> FloatArray:
    """The derivative of the controller's command with respect to the states, ``(.., m, n)``.

    Parameters
    ----------
    controller : Controller
        Acts on ``obs`` (one observation, or the batch it was built for).
    obs : ndarray, shape (n_obs,) or (N, n_obs)
        Where to linearise.
    t : float or ndarray of shape (N,)
        The times of ``obs`` (s).
    to_obs : ndarray, shape (n,)
        State-to-observation scales: ``obs[..., :n] = x * to_obs``.

    Returns
    -------
    ndarray, shape (m, n) or (N, m, n)
        ``d action / d x`` (normalised command per SI state).
    """
    obs = np.asarray(obs, dtype=np.float64)
    n = len(to_obs)
    cols = []
    for c in range(n):
        up, down = obs.copy(), obs.copy()
        up[..., c] += OBS_STEP
        down[..., c] -= OBS_STEP
        da = (np.asarray(controller.act(up, t), dtype=np.float64)
              - np.asarray(controller.act(down, t), dtype=np.float64))
        cols.append(da / (2.0 * OBS_STEP) * to_obs[c])
    return np.stack(cols, axis=-1)


def episode_gains(controller: Controller, records: list[EpisodeRecord], to_obs: FloatArray,
                  batch: bool) -> list[FloatArray]:
    """Each episode's :func:`local_gains` at its :func:`sample_steps`, ``(SAMPLES, m, n)``.

    With ``batch``, the records are the rows of the vector env the controller was built on, and
    it is linearised on all rows at once (one call per sample and state; row ``i`` at its own
    sample steps), as it acts; otherwise one episode at a time. Both give the same numbers:
    a batched ``act`` gives row by row what its single call gives.
    """
    seen = [rec.obs for rec in records]
    if any(o is None for o in seen):  # one rule for both paths: never a record left out
        raise ValueError("a record has no observations (fly it with fly_batch or fly_episode)")
    if not batch:
        return [np.stack([local_gains(controller, rec.obs[k], float(rec.t[k]), to_obs)  # type: ignore[index]
                          for k in sample_steps(len(rec.action))])
                for rec in records]
    steps = np.stack([sample_steps(len(rec.action)) for rec in records])  # (N, SAMPLES)
    rows = np.arange(len(records))
    if getattr(controller, "rowwise", False):
        # every row on its own, whatever the rows: all the samples of all the records at once
        obs = np.concatenate([seen[i][steps[i]] for i in rows])  # type: ignore[index]
        t = np.concatenate([records[i].t[steps[i]] for i in rows])
        K = local_gains(controller, obs, t, to_obs)
        return list(K.reshape(len(records), steps.shape[1], *K.shape[1:]))
    per_slot = [local_gains(controller,
                            np.stack([seen[i][steps[i, j]] for i in rows]),  # type: ignore[index]
                            np.array([records[i].t[steps[i, j]] for i in rows]), to_obs)
                for j in range(steps.shape[1])]
    return [np.stack([g[i] for g in per_slot]) for i in rows]


def group_gains(controllers: list[Controller], groups: list[list[int]],
                records: list[list[EpisodeRecord]], to_obs: FloatArray
                ) -> list[list[FloatArray]]:
    """:func:`episode_gains` (batched) of controllers that flew together, group by group.

    The controllers of a group of :func:`~controllers.joint_feedback.feedback_groups` are
    linearised together, one :class:`~controllers.joint_feedback.JointFeedback` call per sample and
    state on all their rows (row by row each one's own ``act``: the same numbers as
    linearising each alone); any other controller alone.

    Parameters
    ----------
    controllers : list of Controller
        Each built on its block of one vector env, of the same size.
    groups : list of list of int
        :func:`~controllers.joint_feedback.feedback_groups` of ``controllers``.
    records : list of list of EpisodeRecord
        Each controller's records, one per row of its block.
    to_obs : ndarray, shape (n,)
        State-to-observation scales.

    Returns
    -------
    list of list of ndarray
        Per controller, each record's gains ``(SAMPLES, m, n)``.
    """
    out: list[list[FloatArray]] = [[] for _ in controllers]
    for grp in groups:
        if len(grp) == 1:
            (c,) = grp
            out[c] = episode_gains(controllers[c], records[c], to_obs, batch=True)
            continue
        size = len(records[grp[0]])
        joint = JointFeedback([controllers[c] for c in grp],
                              [slice(i * size, (i + 1) * size) for i in range(len(grp))])
        gains = episode_gains(joint, [r for c in grp for r in records[c]], to_obs,  # type: ignore[arg-type]
                              batch=True)
        for i, c in enumerate(grp):
            out[c] = gains[i * size:(i + 1) * size]
    return out


def pair_damping(s1: NDArray[np.complex128], s2: NDArray[np.complex128]
                 ) -> tuple[FloatArray, FloatArray]:
    """Damping ratio and natural frequency (rad/s) of root pairs (NaN if split by zero)."""
    prod = np.real(s1 * s2)
    total = np.real(s1 + s2)
    with np.errstate(invalid="ignore", divide="ignore"):
        omega = np.where(prod > 0, np.sqrt(np.abs(prod)), np.nan)
        zeta = -total / (2.0 * omega)
    return zeta, omega


def _pairs_by_modulus(eig: NDArray[np.complex128]) -> tuple[Any, Any]:
    order = np.argsort(-np.abs(eig), axis=-1, kind="stable")
    e = np.take_along_axis(eig, order, axis=-1)
    return (e[..., 0], e[..., 1]), (e[..., 2], e[..., 3])


def _lateral_pairs(eig: NDArray[np.complex128], vec: NDArray[np.complex128]
                   ) -> tuple[Any, Any]:
    """(Dutch roll, roll/spiral) root pairs of 4-state lateral closed loops ``(M, 4)``.

    The grouping (:func:`_lateral_groups`): a complex root with its conjugate, the remaining
    real roots two by two, the two of most sideslip first; of the two groups, the Dutch roll
    is the one of more sideslip. Done on every row at once for the regular patterns (two
    conjugate pairs, one pair and two real roots, four real roots); a row that fits none (a
    conjugate match shared by two roots, a NaN) goes through the root-by-root rule. Both give
    the same grouping, and so the same roots.
    """
    share = np.abs(vec[:, 0, :]) / (np.abs(vec[:, 0, :]) + np.abs(vec[:, 3, :]) + 1e-300)
    M = len(eig)
    idx = np.arange(4)
    rows = np.arange(M)
    pos = eig.imag > 0
    n_complex = pos.sum(axis=1)
    # the conjugate match of each root: the nearest other root to its conjugate (first of ties)
    dist = np.abs(eig[:, None, :] - np.conj(eig)[:, :, None])  # [k, i, j] = |e_j - conj(e_i)|
    dist[:, idx, idx] = np.inf
    partner = np.argmin(dist, axis=2)
    first_pos = np.argsort(~pos, axis=1, kind="stable")  # the complex roots first, in order
    by_share = np.argsort(-share, axis=1, kind="stable")
    g = np.empty((M, 2, 2), dtype=np.intp)
    # four real roots: by sideslip share, two by two
    g[:, 0] = by_share[:, :2]
    g[:, 1] = by_share[:, 2:]
    # one conjugate pair: the pair, then the two real roots by share
    one = n_complex == 1
    i0 = first_pos[:, 0]
    j0 = partner[rows, i0]
    g[one, 0, 0], g[one, 0, 1] = i0[one], j0[one]
    rest = np.ones((M, 4), dtype=bool)
    rest[rows, i0] = False
    rest[rows, j0] = False
    order = np.argsort(np.where(rest, -share, np.inf), axis=1, kind="stable")
    g[one, 1] = order[one, :2]
    # two conjugate pairs, in the order of their roots of positive imaginary part
    two = n_complex == 2
    i1 = first_pos[:, 1]
    g[two, 0, 0], g[two, 0, 1] = i0[two], j0[two]
    g[two, 1, 0], g[two, 1, 1] = i1[two], partner[rows, i1][two]
    used = np.zeros((M, 4), dtype=np.intp)
    np.add.at(used, (np.repeat(rows, 4), g.reshape(M, 4).ravel()), 1)
    regular = (n_complex <= 2) & (used == 1).all(axis=1) & np.isfinite(share).all(axis=1) & (
        np.isfinite(eig).all(axis=1))
    # the Dutch roll: the group of the larger mean share (the first of a tie)
    mean = share[rows[:, None], g.reshape(M, 4)].reshape(M, 2, 2).sum(axis=2) / 2.0
    swap = mean[:, 1] > mean[:, 0]
    dutch_i = np.where(swap[:, None], g[:, 1], g[:, 0])
    roll_i = np.where(swap[:, None], g[:, 0], g[:, 1])
    dutch = np.take_along_axis(eig, dutch_i, axis=1)
    roll = np.take_along_axis(eig, roll_i, axis=1)
    for k in np.nonzero(~regular)[0]:
        groups = _lateral_groups(eig[k], share[k])
        dutch[k], roll[k] = eig[k][groups[0]], eig[k][groups[1]]
    return (dutch[:, 0], dutch[:, 1]), (roll[:, 0], roll[:, 1])


def _lateral_groups(e: NDArray[np.complex128], w: FloatArray) -> list[list[int]]:
    """The grouping of :func:`_lateral_pairs`, root by root, for one closed loop."""
    complex_ = [i for i in range(4) if e[i].imag > 0]
    groups: list[list[int]] = []
    for i in complex_:  # each with its conjugate
        j = min((j for j in range(4) if j != i), key=lambda j: abs(e[j] - np.conj(e[i])))
        groups.append([i, j])
    rest = [i for i in range(4) if not any(i in g for g in groups)]
    rest.sort(key=lambda i: -w[i])  # real roots: the two of most sideslip pair up
    while rest:
        groups.append(rest[:2])
        rest = rest[2:]
    groups.sort(key=lambda g: -float(np.mean(w[g])))
    return groups


def band(A_cl: FloatArray, A: FloatArray, states: tuple[str, ...], V: FloatArray
         ) -> tuple[NDArray[np.bool_], NDArray[np.bool_]] | None:
    """Whether each frozen closed loop is inside the band, and inside its damping limits.

    Parameters
    ----------
    A_cl : ndarray, shape (M, n, n)
        Frozen closed loops (SI).
    A : ndarray, shape (M, n, n)
        The open loops, for ``Z_alpha``.
    states : tuple of str
        The loop's state names (which modes it has; module notes).
    V : ndarray, shape (M,)
        Airspeed (m/s), for ``n/alpha``.

    Returns
    -------
    (all, damping) : two bool arrays of shape (M,), or None
        None for a loop the band does not cover (the coupled 8-state loop).
    """
    if states not in (PITCH, LONG, LAT):
        return None
    if states == LAT:
        eig, vec = (np.asarray(a, dtype=np.complex128) for a in np.linalg.eig(A_cl))
        (d1, d2), (r1, r2) = _lateral_pairs(eig, vec)
        zd, wd = pair_damping(d1, d2)
        dutch_damp = (zd >= 0.08) & (zd * wd >= 0.15)
        dutch_freq = wd >= 0.4
        coupled = np.abs(np.imag(r1)) > 0
        zr, wr = pair_damping(r1, r2)
        fast = np.minimum(np.real(r1), np.real(r2))  # the roll root
        slow = np.maximum(np.real(r1), np.real(r2))  # the spiral root
        with np.errstate(divide="ignore"):
            real_ok = (fast < 0) & (-1.0 / fast <= 1.4) & (
                (slow <= 0) | (np.log(2.0) / np.maximum(slow, 1e-300) >= 20.0))
        roll_ok = np.where(coupled, zr * wr >= 0.5, real_ok)
        damping = dutch_damp & roll_ok
        return damping & dutch_freq, damping
    eig = np.linalg.eigvals(A_cl).astype(np.complex128)
    if states == PITCH:
        s1, s2 = eig[:, 0], eig[:, 1]
        phugoid_ok = np.ones(len(eig), dtype=bool)
    else:
        (s1, s2), (p1, p2) = _pairs_by_modulus(eig)
        zp, _ = pair_damping(p1, p2)
        phugoid_ok = zp >= 0.04
    zs, ws = pair_damping(s1, s2)
    ia = states.index("d_alpha")
    n_alpha = V * -A[:, ia, ia] / G0  # g per rad
    with np.errstate(invalid="ignore", divide="ignore"):
        cap = np.where(n_alpha > 0, ws**2 / n_alpha, np.nan)
    damping = (zs >= 0.30) & (zs <= 2.0) & phugoid_ok
    return damping & (cap >= 0.085) & (cap <= 3.6), damping


Frozen = dict[tuple[Any, ...], tuple[FloatArray, FloatArray, FloatArray]]
"""The frozen plants at an episode's samples, kept by :func:`handling_metrics` by the
episode's length, scale factors and sample times."""


def handling_metrics(env: Any, records: list[EpisodeRecord], gains: list[FloatArray],
                     frozen: Frozen | None = None) -> list[dict[str, float | None]]:
    """``hq_share`` and ``hq_damping_share`` of each episode (None where not covered).

    Parameters
    ----------
    env : gymnasium.Env or gymnasium.vector.VectorEnv
        The scenario's environment (its plant and action limits).
    records : list of EpisodeRecord
        The episodes, with their observations and scale factors.
    gains : list of ndarray, shape (SAMPLES, m, n)
        Each episode's :func:`local_gains` at its :func:`sample_steps`.
    frozen : dict, optional
        The frozen plants already computed for ``env`` (filled in): episodes of one length and
        scale factors (every clean episode of a scenario, whatever its controller) share them.
    """
    spec = env.unwrapped.config
    plant = spec.plant
    states = tuple(s.name for s in plant.states)
    u_max = np.asarray(spec.u_max, dtype=np.float64)
    out: list[dict[str, float | None]] = []
    frozen = {} if frozen is None else frozen
    for rec, K in zip(records, gains, strict=True):
        k = sample_steps(len(rec.action))
        if rec.scales is None:
            raise ValueError("the record has no scale factors (fly it with fly_batch or "
                             "fly_episode)")
        key = (len(rec.action), tuple(rec.scales.tolist()), rec.t[k].tobytes())
        if key not in frozen:
            A, B, _ = plant.system(k, key[1], False)
            V, _ = plant.flight_condition(rec.t[k])
            frozen[key] = (A, B, np.asarray(V, dtype=np.float64))
        A, B, V = frozen[key]
        if B.shape[-1] != len(u_max):
            raise ValueError(f"the plant has {B.shape[-1]} inputs for {len(u_max)} actions")
        A_cl = A + B @ (u_max[:, None] * K)
        inside = band(A_cl, A, states, V)
        if inside is None:
            out.append(dict.fromkeys(HQ_KEYS))
            continue
        out.append({"hq_share": float(np.mean(inside[0])),
                    "hq_damping_share": float(np.mean(inside[1]))})
    return out
