"""The RL benchmark protocol: a resumable sweep of training runs, their evaluation and report.

The plan (:func:`plan`) is every (family, algorithm, training seed): at least five seeds of
PPO and two of SAC and TD3 per family by default. Each run is trained
(:func:`~controllers.rl.train.train_run`), then evaluated on full episodes
(:func:`evaluate_run`): the family's clean and disturbed comparison scenarios, each on the
comparison's seeds :data:`~controllers.rl.evaluate.EVAL_SEEDS`, as cost over the TV-LQR's
cost on the same episode, and the action at zero error along the profile (the offset
metric). A finished step leaves its file (``run.json``, ``eval.json``); a rerun skips it, so
the sweep resumes run by run and spans sessions. A corrupt file is named and its step redone.

:func:`report` gathers the finished runs: per family, algorithm and condition, the IQM over
training seeds of the per-seed median cost ratio, its 95 % stratified-bootstrap interval and
the divergence count (:func:`~controllers.rl.stats.aggregate_cost_ratio`), as a Markdown
table, and the learning curves as PNGs (median and 95 % band over seeds).
"""

from __future__ import annotations

import hashlib
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from controllers.files import CorruptFileError, atomic_write_bytes, atomic_write_json, read_json
from controllers.rl.evaluate import EVAL_SEEDS, Evaluation, evaluate, zero_state_actions
from controllers.rl.tasks import (
    FAMILIES,
    HOLDOUT_FAMILIES,
    RESIDUAL_FAMILIES,
    Normalizer,
    family,
)

__all__ = [
    "OOD",
    "SEEDS",
    "evaluate_ood",
    "evaluate_run",
    "load_actor",
    "plan",
    "policy_fingerprint",
    "publish",
    "report",
    "report_ood",
    "run_one",
    "run_ood",
]

SEEDS: dict[str, int] = {"ppo": 5, "sac": 2, "td3": 2, "ppo-residual": 3}
"""Training seeds per algorithm in the default plan."""


def plan(families: Sequence[str] = FAMILIES, seeds: dict[str, int] | None = None
         ) -> list[tuple[str, str, int]]:
    """The runs, ordered so that a partial sweep is useful: seeds 0 and 1 of every pair first.

    On a family of :data:`~controllers.rl.tasks.RESIDUAL_FAMILIES` only the residual trains.
    """
    seeds = dict(SEEDS if seeds is None else seeds)
    runs = []
    for first in (True, False):
        for fam in families:
            for algo, n in seeds.items():
                if fam in RESIDUAL_FAMILIES and algo != "ppo-residual":
                    continue
                for s in range(n):
                    if (s < 2) == first:
                        runs.append((fam, algo, s))
    return runs


def run_dir(out: Path, fam: str, algo: str, seed: int) -> Path:
    """Folder of one run."""
    return Path(out) / fam / algo / f"seed{seed}"


def policy_fingerprint(policy: bytes) -> str:
    """The fingerprint of a policy file's bytes as the actor evaluates it (16 hex digits).

    A hash of the bytes and of :data:`controllers.rl.actor.NUMERICS`: a republished policy,
    or the same policy evaluated with other arithmetic, has another one.
    """
    from controllers.rl.actor import NUMERICS

    return hashlib.sha256(policy + NUMERICS.encode()).hexdigest()[:16]


def load_actor(folder: Path, name: str | None = None) -> Any:
    """The :class:`~controllers.rl.actor.NumpyActor` of a finished run's folder.

    For a residual run, its :class:`~controllers.rl.residual.ResidualActor` (unbound: the
    comparison and :func:`~controllers.rl.evaluate.evaluate` bind it to each scenario).

    Raises
    ------
    FileNotFoundError
        If the run is not finished.
    CorruptFileError
        If ``run.json`` or ``policy.zip`` cannot be read (named).
    """
    import stable_baselines3 as sb3

    from controllers.rl.actor import NumpyActor
    from controllers.rl.train import RESIDUAL, sb3_algorithm

    meta = read_json(folder / "run.json", ("algo", "normalizer"))
    if not (folder / "policy.zip").is_file():
        # SB3 would append ".zip" and name a file that was never meant
        raise FileNotFoundError(f"{folder / 'policy.zip'} is missing: the run's policy was "
                                "not kept (the sweep's policies are not committed; retrain "
                                "the run, or use the published one in policies/)")
    try:
        cls: Any = {"ppo": sb3.PPO, "sac": sb3.SAC, "td3": sb3.TD3}[sb3_algorithm(meta["algo"])]
    except ValueError as exc:
        raise CorruptFileError(folder / "run.json", str(exc)) from None
    try:
        model = cls.load(folder / "policy.zip", device="cpu")
    except FileNotFoundError:
        raise
    except Exception as exc:  # a truncated or foreign zip: SB3 raises several kinds
        raise CorruptFileError(folder / "policy.zip", f"{type(exc).__name__}: {exc}") from None
    actor = NumpyActor(model, Normalizer.from_json(meta["normalizer"]),
                       name=name or meta["algo"])
    # what the comparison's episode cache is keyed on: the policy's bytes and the arithmetic
    actor.fingerprint = policy_fingerprint((folder / "policy.zip").read_bytes())
    if meta["algo"] == RESIDUAL:
        from controllers.rl.residual import ResidualActor

        return ResidualActor(actor, name=actor.name)
    return actor


def evaluate_run(folder: Path, fam_name: str, cache: Path,
                 seeds: Sequence[int] = EVAL_SEEDS) -> dict[str, Any]:
    """Evaluate a finished run on full episodes (module notes) and write ``eval.json``."""
    fam = family(fam_name)
    actor = load_actor(folder)
    t0 = time.perf_counter()
    out: dict[str, Any] = {"seeds": list(seeds)}
    for cond in ("clean", "disturbed"):
        out[cond] = evaluate(actor, fam.scenarios(cond), seeds, cache).to_json()
    t, a = zero_state_actions(actor, fam.scenarios("clean")[0])
    out["zero_state_action"] = {"t": t.tolist(), "action": a.tolist(),
                                "max_abs": float(np.abs(a).max())}
    out["wall_time_s"] = time.perf_counter() - t0
    atomic_write_json(folder / "eval.json", out)
    return out


OOD: dict[str, tuple[str, ...]] = {
    "reentry_pitch": ("betts70", "betts70-disturbed"),
    "minor_circle_long": ("mc-long-r0.5-eps0.003", "mc-long-r0.5-eps0.01"),
    "minor_circle_lat": ("mc-lat-r0.5-eps0.003", "mc-lat-r0.5-eps0.01"),
}
"""Out-of-distribution scenarios of each family: another entry (Betts' heat-limited optimum)
for the re-entry policies, trained on the Shuttle entry; faster speed programs (eps = 3e-3
and 1e-2) for the minor-circle policies, trained at eps = 1e-3."""


def evaluate_ood(folder: Path, fam_name: str, cache: Path,
                 seeds: Sequence[int] = EVAL_SEEDS) -> dict[str, Any]:
    """Evaluate a finished run on its family's :data:`OOD` scenarios; writes ``ood.json``."""
    from controllers.compare.scenarios import scenarios

    main, sweep = scenarios(full=True)
    by_name = {s.name: s for s in main + sweep}
    actor = load_actor(folder)
    ev = evaluate(actor, [by_name[n] for n in OOD[fam_name]], seeds, cache)
    out = {"seeds": list(seeds), "ood": ev.to_json()}
    atomic_write_json(folder / "ood.json", out)
    return out


def publish(out: str | Path, dest: str | Path, fam: str, algo: str, seed: int = 0) -> Path:
    """Copy a finished run into ``dest/<algo>_<family>/`` (the comparison's learned rows).

    Copies ``policy.zip``, ``run.json`` (seed, budget, wall time, hyperparameters, versions,
    normaliser, learning curve) and ``eval.json``, each atomically.
    """
    src = run_dir(Path(out), fam, algo, seed)
    read_json(src / "run.json", ("algo", "normalizer"))
    read_json(src / "eval.json", ("clean", "disturbed"))
    target = Path(dest) / f"{algo}_{fam}"
    for name in ("policy.zip", "run.json", "eval.json"):
        atomic_write_bytes(target / name, (src / name).read_bytes())
    return target


def _finished(path: Path, keys: tuple[str, ...]) -> bool:
    if not path.exists():
        return False
    try:
        read_json(path, keys)
    except CorruptFileError as exc:
        print(f"redoing: {exc}")
        path.rename(path.with_suffix(".corrupt"))
        return False
    return True


def run_one(out: str | Path, fam: str, algo: str, seed: int, *,
            timesteps: int | None = None, progress_bar: bool = False,
            seeds: Sequence[int] = EVAL_SEEDS, curriculum: bool = False) -> str:
    """Train (unless finished) and evaluate (unless done) one run; a one-line status.

    ``curriculum`` trains in the family's curriculum stages
    (:func:`~controllers.rl.train.train_run`).
    """
    from controllers.rl.train import train_run

    out = Path(out)
    folder = run_dir(out, fam, algo, seed)
    status = []
    if _finished(folder / "run.json", ("algo", "normalizer", "curve")) and (
            folder / "policy.zip").exists():
        status.append("trained before")
    else:
        meta = train_run(fam, algo, seed, out, timesteps=timesteps, progress_bar=progress_bar,
                         curriculum=curriculum)
        status.append(f"trained {meta['timesteps']} steps in {meta['wall_time_s']:.0f} s")
    if _finished(folder / "eval.json", ("clean", "disturbed")):
        status.append("evaluated before")
    else:
        ev = evaluate_run(folder, fam, out / "cache", seeds)
        status.append(f"evaluated in {ev['wall_time_s']:.0f} s")
    return f"{fam} {algo} seed {seed}: " + ", ".join(status)


def run_ood(out: str | Path, fam: str, algo: str, seed: int,
            seeds: Sequence[int] = EVAL_SEEDS) -> str:
    """Evaluate a finished run out of distribution (unless done); a one-line status."""
    folder = run_dir(Path(out), fam, algo, seed)
    if _finished(folder / "ood.json", ("ood",)):
        return f"{fam} {algo} seed {seed}: OOD evaluated before"
    t0 = time.perf_counter()
    evaluate_ood(folder, fam, Path(out) / "cache", seeds)
    return f"{fam} {algo} seed {seed}: OOD evaluated in {time.perf_counter() - t0:.0f} s"


def report_ood(out: str | Path, n_resamples: int = 2000) -> str:
    """The out-of-distribution table (Markdown): one row per family, algorithm and scenario."""
    from controllers.rl.stats import aggregate_cost_ratio

    out = Path(out)
    lines = ["| family | algorithm | scenario | IQM cost/TV-LQR | CI low | CI high | seeds | "
             "episodes | divergences |", "|---|---|---|---:|---:|---:|---:|---:|---:|"]
    for fam in FAMILIES:
        for algo in SEEDS:
            evs = []
            for folder in sorted((out / fam / algo).glob("seed*")):
                try:
                    evs.append(Evaluation.from_json(read_json(folder / "ood.json",
                                                              ("ood",))["ood"]))
                except (FileNotFoundError, CorruptFileError):
                    continue
            if len(evs) < 2:
                continue
            for i, name in enumerate(evs[0].scenarios):
                r = np.stack([e.ratio[i] for e in evs])
                d = np.stack([e.diverged[i] for e in evs])
                sm = aggregate_cost_ratio(r, d, n_resamples=n_resamples)
                lines.append(f"| {fam} | {algo} | {name} | {sm.ci.point:.4g} | "
                             f"{sm.ci.low:.4g} | {sm.ci.high:.4g} | {sm.n_seeds} | "
                             f"{sm.n_episodes} | {sm.divergences} |")
    text = "\n".join(lines) + "\n"
    atomic_write_bytes(out / "results-ood.md", text.encode())
    return text


def report(out: str | Path, n_resamples: int = 2000) -> str:
    """The results table (Markdown) of the finished runs, and the learning-curve PNGs."""
    from controllers.rl.curves import learning_curve_band, plot_learning_curves
    from controllers.rl.stats import aggregate_cost_ratio
    from controllers.rl.table import TableRow, markdown_table

    out = Path(out)
    rows: list[TableRow] = []
    lines: list[str] = []
    for fam in FAMILIES + HOLDOUT_FAMILIES + RESIDUAL_FAMILIES:
        bands = {}
        for algo in SEEDS:
            evs, curves = [], []
            for folder in sorted((out / fam / algo).glob("seed*")):
                try:
                    ev = read_json(folder / "eval.json", ("clean", "disturbed"))
                    meta = read_json(folder / "run.json", ("curve", "wall_time_s"))
                except (FileNotFoundError, CorruptFileError):
                    continue
                evs.append((ev, meta))
                curves.append(meta["curve"])
            if len(evs) < 2:
                continue
            for cond in ("clean", "disturbed"):
                e = [Evaluation.from_json(ev[cond]) for ev, _ in evs]
                ratio = np.stack([x.ratio.ravel() for x in e])
                div = np.stack([x.diverged.ravel() for x in e])
                summary = aggregate_cost_ratio(ratio, div, n_resamples=n_resamples)
                rows.append(TableRow.from_summary(fam, algo, cond, summary))
            walls = [m["wall_time_s"] for _, m in evs]
            steps = sorted({m["timesteps"] for _, m in evs})
            offs = [ev["zero_state_action"]["max_abs"] for ev, _ in evs]
            lines.append(f"- {fam} / {algo}: {len(evs)} seeds, {steps} env steps each, "
                         f"training wall time {min(walls):.0f}-{max(walls):.0f} s; "
                         f"max |action at zero error| {max(offs):.2g}")
            bands[algo] = learning_curve_band(
                [np.array([c["steps"] for c in cv]) for cv in curves],
                [np.array([c["median_ratio"] for c in cv]) for cv in curves], cap=1e4,
                n_resamples=n_resamples)
        if bands:
            plot_learning_curves(bands, out / f"curves-{fam}.png",
                                 title=f"{fam}: full clean episodes while training on windows")
    text = markdown_table(rows) + "\n\n" + "\n".join(lines) + "\n"
    atomic_write_bytes(out / "results.md", text.encode())
    return text
