"""Hyperparameter search for the RL benchmark: one resumable Optuna study per family and algorithm.

A trial trains one run (:func:`~controllers.rl.train.train_run`) with sampled hyperparameters,
on the family's task windows, for :data:`TRIAL_FRACTION` of the hyperparameter file's budget,
with training seed :data:`TUNE_SEED` (not one of the sweep's seeds). It is scored on the
learning-curve episodes (full clean episodes of the family's scenarios on
:data:`~controllers.rl.train.CURVE_SEEDS`), never on the evaluation seeds
:data:`~controllers.rl.evaluate.EVAL_SEEDS`, so that the reported results are not tuned on:

* objective: ``log10`` of the median cost over the TV-LQR's at the end of the trial (a
  diverged episode counts as :data:`CAP`), minimised;
* the curve's intermediate points are reported to Optuna's median pruner, which stops a
  trial worse than the median of the earlier ones at the same step, from half its budget on
  (early points of a learning curve rank runs poorly);
* trial 0 is the file's own block (enqueued), so the study says whether the search beats it;
* the sampler is TPE with :data:`STARTUP_TRIALS` random trials first, seeded by the number of
  trials the study holds (so a run is reproducible, and a resumed one draws new points).

A study lives in an Optuna journal file, ``DIR/<family>-<algo>.journal``: append-only, so a
crash loses at most the running trial. On resume, a trial left running by a killed process is
marked failed and replaced; finished trials are never rerun. :func:`summarise` writes
``DIR/<family>-<algo>.json`` (every trial, the best, the file's own) and :func:`report` the
Markdown table of every study.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from controllers.files import CorruptFileError, atomic_write_bytes, atomic_write_json, read_json
from controllers.rl.train import hyperparameters, sb3_algorithm, train_run

__all__ = ["CAP", "STARTUP_TRIALS", "TRIAL_FRACTION", "TUNE_SEED", "report", "sample",
           "summarise", "tune"]

TUNE_SEED = 1000
"""Training seed of every trial (the sweep uses 0 to 4)."""
TRIAL_FRACTION: dict[str, float] = {"ppo": 0.25, "sac": 1 / 3, "td3": 1 / 3}
"""Budget of a trial, as a fraction of the hyperparameter file's ``n_timesteps``."""
STARTUP_TRIALS = 3
"""Random trials (after the enqueued file block) before TPE models the results."""
CAP = 1e4
"""Cost ratio a diverged or non-finite trial is scored as."""


def _width(trial: Any, choices: tuple[int, ...]) -> int:
    return int(trial.suggest_categorical("width", list(choices)))


def sample(algo: str, trial: Any, base: dict[str, Any]) -> dict[str, Any]:
    """Hyperparameters for ``trial``: ``base`` (the file's block) with the searched keys drawn.

    Parameters
    ----------
    algo : {"ppo", "sac", "td3", "ppo-residual"}
        Algorithm; the residual PPO searches PPO's space.
    trial : optuna.Trial
        The trial (its ``suggest_*`` calls draw the values).
    base : dict
        The hyperparameter file's block; the keys not searched are kept (``n_envs``,
        ``n_timesteps``, ``buffer_size``, ...).

    Returns
    -------
    dict
        A full block, as :func:`~controllers.rl.train.hyperparameters` returns.
    """
    h = dict(base)
    pk = dict(h.get("policy_kwargs", {}))
    kind = sb3_algorithm(algo)
    h["learning_rate"] = trial.suggest_float("learning_rate", 1e-4, 1e-3, log=True)
    h["gamma"] = trial.suggest_categorical("gamma", [0.98, 0.99, 0.995])
    if kind == "ppo":
        h["n_steps"] = trial.suggest_categorical("n_steps", [256, 512, 1024])
        h["batch_size"] = trial.suggest_categorical("batch_size", [64, 128, 256])
        h["gae_lambda"] = trial.suggest_categorical("gae_lambda", [0.9, 0.95, 0.98])
        h["n_epochs"] = trial.suggest_categorical("n_epochs", [5, 10, 20])
        h["clip_range"] = trial.suggest_categorical("clip_range", [0.1, 0.2, 0.3])
        pk["log_std_init"] = trial.suggest_float("log_std_init", -2.5, -0.5)
        w = _width(trial, (64, 128))
        pk["net_arch"] = {"pi": [w, w], "vf": [w, w]}
    else:
        h["batch_size"] = trial.suggest_categorical("batch_size", [128, 256, 512])
        h["tau"] = trial.suggest_categorical("tau", [0.005, 0.01, 0.02])
        h["learning_starts"] = trial.suggest_categorical("learning_starts", [1000, 2000, 5000])
        w = _width(trial, (64, 128, 256))
        pk["net_arch"] = [w, w]
        if kind == "sac":
            h["ent_coef"] = trial.suggest_categorical("ent_coef", ["auto", "auto_0.1"])
        else:
            h["action_noise_sigma"] = trial.suggest_categorical("action_noise_sigma",
                                                                [0.05, 0.1, 0.2])
    h["policy_kwargs"] = pk
    return h


def _file_params(algo: str, base: dict[str, Any]) -> dict[str, Any]:
    """The file's block as the searched parameters (the enqueued trial 0)."""
    kind = sb3_algorithm(algo)
    pk = base.get("policy_kwargs", {})
    arch = pk.get("net_arch", [64, 64])
    width = arch["pi"][0] if isinstance(arch, dict) else arch[0]
    p: dict[str, Any] = {"learning_rate": base["learning_rate"], "gamma": base["gamma"],
                         "width": width}
    if kind == "ppo":
        p.update({k: base[k] for k in ("n_steps", "batch_size", "gae_lambda", "n_epochs",
                                       "clip_range")})
        p["log_std_init"] = pk.get("log_std_init", 0.0)
    else:
        p.update({k: base[k] for k in ("batch_size", "tau", "learning_starts")})
        if kind == "sac":
            p["ent_coef"] = base.get("ent_coef", "auto")
        else:
            p["action_noise_sigma"] = base["action_noise_sigma"]
    return p


def _score(ratio: float) -> float:
    return math.log10(min(ratio, CAP)) if math.isfinite(ratio) and ratio > 0 else math.log10(CAP)


def _study(folder: Path, fam: str, algo: str, warmup: int = 0) -> Any:
    import optuna
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    folder.mkdir(parents=True, exist_ok=True)
    storage = JournalStorage(JournalFileBackend(str(folder / f"{fam}-{algo}.journal")))
    return optuna.create_study(  # (the sampler is set by tune, from the trials so far)
        study_name=f"{fam}-{algo}", storage=storage, direction="minimize", load_if_exists=True,
        pruner=optuna.pruners.MedianPruner(n_startup_trials=STARTUP_TRIALS,
                                           n_warmup_steps=warmup))


def tune(folder: str | Path, fam: str, algo: str, n_trials: int = 6,
         log: Callable[[str], None] = print) -> dict[str, Any]:
    """Run the study of ``(fam, algo)`` until it holds ``n_trials`` finished trials.

    Parameters
    ----------
    folder : str or Path
        Where the journal, the summary and the trials' scratch runs go.
    fam, algo : str
        Family and algorithm.
    n_trials : int
        Finished (complete or pruned) trials the study should hold.
    log : callable
        Receives a line per finished trial.

    Returns
    -------
    dict
        The summary :func:`summarise` writes.
    """
    import optuna
    from optuna.trial import TrialState

    if int(n_trials) != n_trials or n_trials < 1:
        raise ValueError(f"n_trials must be a positive integer, got {n_trials!r}")
    folder = Path(folder)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    base = hyperparameters(algo, fam)
    budget = max(1, round(base["n_timesteps"] * TRIAL_FRACTION[sb3_algorithm(algo)]))
    study = _study(folder, fam, algo, warmup=budget // 2)
    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        study.tell(t.number, state=TrialState.FAIL)  # left running by a killed process
    if not study.trials:
        study.enqueue_trial(_file_params(algo, base), user_attrs={"file_block": True})
    # seeded by the trials so far: a resumed study draws new points, not the first ones again
    study.sampler = optuna.samplers.TPESampler(seed=len(study.trials),
                                               n_startup_trials=STARTUP_TRIALS + 1)
    done = len(study.get_trials(deepcopy=False,
                                states=(TrialState.COMPLETE, TrialState.PRUNED)))

    def objective(trial: Any) -> float:
        hyper = sample(algo, trial, base)
        t0 = time.perf_counter()

        def on_curve(steps: int, ratio: float) -> None:
            trial.set_user_attr("wall_time_s", time.perf_counter() - t0)
            trial.report(_score(ratio), steps)
            if trial.should_prune():
                raise optuna.TrialPruned()

        meta = train_run(fam, algo, TUNE_SEED, folder / "trials", timesteps=budget,
                         progress_bar=False, tensorboard=False, hyper=hyper, on_curve=on_curve)
        trial.set_user_attr("wall_time_s", time.perf_counter() - t0)
        return _score(float(meta["curve"][-1]["median_ratio"]))

    def callback(study: Any, trial: Any) -> None:
        value = "pruned" if trial.state == TrialState.PRUNED else (
            f"{10 ** trial.value:.3g}x" if trial.value is not None else str(trial.state))
        log(f"{fam} {algo} trial {trial.number}: {value} {trial.params}")
        summarise(folder, fam, algo, budget)

    if done < n_trials:
        study.optimize(objective, n_trials=n_trials - done, callbacks=[callback],
                       catch=(FloatingPointError, ValueError, RuntimeError))
    return summarise(folder, fam, algo, budget)


def summarise(folder: str | Path, fam: str, algo: str, budget: int) -> dict[str, Any]:
    """Write ``folder/<fam>-<algo>.json`` from the study's journal; returns its contents.

    Ratios are ``10 ** objective`` (cost over the TV-LQR's, median of the curve episodes; a
    pruned trial's is its last reported point).
    """
    from optuna.trial import TrialState

    folder = Path(folder)
    study = _study(folder, fam, algo)
    trials = []
    for t in study.get_trials(deepcopy=False):
        if t.state == TrialState.COMPLETE:
            value = t.value
        elif t.state == TrialState.PRUNED and t.intermediate_values:
            value = t.intermediate_values[max(t.intermediate_values)]
        else:
            value = None
        trials.append({"number": t.number, "state": t.state.name,
                       "ratio": None if value is None else 10 ** value,
                       "params": t.params, "file_block": bool(t.user_attrs.get("file_block")),
                       "wall_time_s": t.user_attrs.get("wall_time_s")})
    complete = [t for t in trials if t["state"] == "COMPLETE"]
    best = min(complete, key=lambda t: t["ratio"]) if complete else None
    own = next((t for t in trials if t["file_block"]), None)
    out = {"family": fam, "algo": algo, "trial_budget": int(budget), "seed": TUNE_SEED,
           "objective": "log10 median cost/TV-LQR, full clean episodes, curve seeds",
           "trials": trials, "best": best, "file_block": own}
    atomic_write_json(folder / f"{fam}-{algo}.json", out)
    return out


def _params(params: dict[str, Any]) -> str:
    return ", ".join(f"{k}={v:.3g}" if isinstance(v, float) else f"{k}={v}"
                     for k, v in params.items())


def report(folder: str | Path) -> str:
    """The Markdown table of the studies summarised in ``folder`` (``results-tune.md``)."""
    folder = Path(folder)
    lines = ["| family | algorithm | trials (pruned) | steps per trial | file's block | best | "
             "best trial's parameters | search wall time |",
             "|---|---|---:|---:|---:|---:|---|---:|"]
    for path in sorted(folder.glob("*.json")):
        try:
            s = read_json(path, ("family", "algo", "trials"))
        except CorruptFileError as exc:
            lines.append(f"| {path.name} | unreadable: {exc} | | | | | | |")
            continue
        done = [t for t in s["trials"] if t["state"] in ("COMPLETE", "PRUNED")]
        pruned = sum(t["state"] == "PRUNED" for t in done)
        wall = sum(t["wall_time_s"] or 0.0 for t in done)
        own = s["file_block"]["ratio"] if s.get("file_block") else None
        best = s.get("best") or {}
        best_cell = ("-" if not best else "every trial diverged" if best["ratio"] >= CAP
                     else f"{best['ratio']:.3g}x (trial {best['number']})")
        own_cell = "-" if own is None else "diverged" if own >= CAP else f"{own:.3g}x"
        if best and best["ratio"] >= CAP:
            best = {}  # no parameters to show
        lines.append(
            f"| {s['family']} | {s['algo']} | {len(done)} ({pruned}) | {s['trial_budget']} | "
            f"{own_cell} | {best_cell} | "
            f"{_params(best.get('params', {}))} | {wall / 60:.0f} min |")
    text = "\n".join(lines) + "\n"
    atomic_write_bytes(folder / "results-tune.md", text.encode())
    return text
