"""Probes of why SAC and TD3 diverge on the minor circle: variants of their blocks, diagnosed.

Run from the repository root::

    MPLBACKEND=Agg .venv/bin/python benchmarks/rl_offpolicy.py [--only TAG ...]

Each variant is the family's block of ``hyperparams/<algo>.yml`` with a few keys changed
(:data:`VARIANTS`), trained once (training seed 0, :func:`controllers.rl.train.train_run`,
three learning-curve points) into ``benchmarks/results/rl-variants/<tag>/``. The trained policy
then flies the family's clean scenarios on seeds 0 and 1 (full episodes, as ``hypergym
compare`` flies them), and the script records, per episode, whether it diverged, when, and
which state crossed its limit first, with the largest state over its dispersion half-width at
a quarter, a half and three quarters of the flight. Resumable variant by variant: a variant
with a ``diagnosis.json`` is not redone, one with a finished run is not retrained.
Writes ``benchmarks/results/rl-variants/summary.md``.
"""

from __future__ import annotations

import os

# one BLAS thread, as the protocol's runs (set before numpy is imported)
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "results" / "rl-variants"

VARIANTS: dict[str, tuple[str, str, int, dict[str, Any]]] = {
    # tag: (family, algorithm, budget in env steps, changed keys)
    "sac-long-penalty1e3": ("minor_circle_long", "sac", 90_000, {"terminal_penalty": 1e3}),
    "sac-long-penalty1e4": ("minor_circle_long", "sac", 90_000, {"terminal_penalty": 1e4}),
    "sac-long-gamma0.998": ("minor_circle_long", "sac", 120_000, {"gamma": 0.998}),
    "td3-long-gamma0.998": ("minor_circle_long", "td3", 120_000, {"gamma": 0.998}),
}
"""The variants: a terminal penalty (scaled reward units, about the cost of 1 and 10 steps at
the divergence limits), and a longer discount horizon (500 steps, 25 s, beyond the 15 s
window)."""

DIAGNOSIS_SEEDS = (0, 1)


def hyper_of(tag: str) -> dict[str, Any]:
    """The hyperparameters variant ``tag`` trains with."""
    from controllers.rl.train import hyperparameters

    fam, algo, _, changed = VARIANTS[tag]
    hyper = hyperparameters(algo, fam)
    hyper["terminal_penalty"] = 0.0
    hyper["eval_points"] = 3
    hyper.update(changed)
    return hyper


def diagnose(folder: Path, fam_name: str, algo: str) -> list[dict[str, Any]]:
    """Fly the trained policy on the family's clean scenarios; one row per episode."""
    from controllers.compare.runner import fly_episode
    from controllers.rl.protocol import load_actor
    from controllers.rl.tasks import family

    actor = load_actor(folder, algo)
    rows = []
    for scenario in family(fam_name).scenarios("clean"):
        env = scenario.make_env()
        spec = env.unwrapped.config
        for seed in DIAGNOSIS_SEEDS:
            rec = fly_episode(env, actor, seed)
            over = np.abs(rec.x) / spec.initial_bounds
            n = len(rec.x) - 1
            crossed = np.nonzero(np.abs(rec.x[-1]) > spec.limits)[0]
            rows.append({
                "scenario": scenario.name, "seed": seed, "diverged": bool(rec.terminated),
                "t_end_s": float(rec.t[-1] - rec.t[0]),
                "horizon_s": float(spec.n_steps * spec.dt),
                "first_state_over": spec.obs_names[int(crossed[0])] if len(crossed) else None,
                "max_over_dispersion": {f"{q:g}": float(over[round(q * n)].max())
                                        for q in (0.25, 0.5, 0.75)}})
        env.close()
    return rows


def run(tag: str, out: Path) -> dict[str, Any]:
    """Train (unless finished) and diagnose variant ``tag``; its summary (also written)."""
    from controllers.files import atomic_write_json, read_json
    from controllers.rl.protocol import run_dir
    from controllers.rl.train import train_run

    fam, algo, budget, changed = VARIANTS[tag]
    root = out / tag
    done = root / "diagnosis.json"
    if done.exists():
        return dict(read_json(done, ("tag", "episodes")))
    folder = run_dir(root, fam, algo, 0)
    if (folder / "run.json").exists() and (folder / "policy.zip").exists():
        meta = dict(read_json(folder / "run.json", ("curve",)))
    else:
        meta = train_run(fam, algo, 0, root, timesteps=budget, progress_bar=True,
                         tensorboard=False, hyper=hyper_of(tag))
    summary = {"tag": tag, "family": fam, "algo": algo, "changed": changed,
               "timesteps": meta["timesteps"], "wall_time_s": meta["wall_time_s"],
               "curve": [{"steps": c["steps"], "median_ratio": c["median_ratio"],
                          "diverged": c["diverged"],
                          "episodes": int(np.size(c["ratios"]))}
                         for c in meta["curve"]],
               "episodes": diagnose(folder, fam, algo)}
    atomic_write_json(done, summary)
    return summary


def table(summaries: list[dict[str, Any]]) -> str:
    """The markdown summary of the variants."""
    lines = ["| variant | changed | steps | wall time | learning curve: median cost/TV-LQR "
             "(diverged/episodes) | full clean episodes diverged | divergence time / "
             "episode length | first state over its limit |",
             "|---|---|---:|---:|---|---:|---|---|"]
    for s in summaries:
        curve = ", ".join(f"{c['steps'] // 1000}k: {c['median_ratio']:.3g} "
                          f"({c['diverged']}/{c['episodes']})" for c in s["curve"])
        eps = s["episodes"]
        div = [e for e in eps if e["diverged"]]
        when = (f"{np.median([e['t_end_s'] for e in div]):.1f} s / "
                f"{eps[0]['horizon_s']:.1f} s (median)" if div else "")
        states = sorted({str(e["first_state_over"]) for e in div})
        changed = ", ".join(f"{k} = {v:g}" for k, v in s["changed"].items())
        lines.append(f"| {s['tag']} | {changed} | {s['timesteps']} | "
                     f"{s['wall_time_s']:.0f} s | {curve} | {len(div)}/{len(eps)} | {when} | "
                     f"{', '.join(states)} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    """Run the missing variants and write the summary."""
    from controllers.files import atomic_write_bytes

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="+", choices=list(VARIANTS), default=list(VARIANTS))
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args(argv)
    import torch

    torch.set_num_threads(1)
    summaries = [run(tag, args.out) for tag in args.only]
    text = table(summaries)
    atomic_write_bytes(args.out / "summary.md", text.encode())
    print(text)


if __name__ == "__main__":
    main()
