"""``hypergym compare --all``, per-episode against batched, for the designed or learned controllers.

    MPLBACKEND=Agg python benchmarks/compare_all.py --runner per-episode   # hours; resumable
    MPLBACKEND=Agg python benchmarks/compare_all.py --runner batched
    MPLBACKEND=Agg python benchmarks/compare_all.py --report

The per-episode runner takes hours on ``--all`` (five or more: the 6-DoF entry alone flies
14,374 steps of three RK4 sub-steps an episode, one row at a time), longer than one working
session, so this benchmark times ``--all`` in units and can stop and resume between them:

* the scenarios of ``--all`` (the main scenarios, then the sweeps, each name once, in the
  order ``hypergym compare --all`` flies them; the model-mismatch scenarios flown on the
  nonlinear equations last), 20 episodes, the designed controllers (:data:`DESIGNED`) or,
  with ``--group learned``, the learned ones (:data:`LEARNED`; a scenario without a policy
  for them skips them, as ``hypergym compare`` does), serial, each unit flown by
  :func:`controllers.compare.runner.run_comparison` into an empty folder: its nominal,
  designs, flights, metrics and cache writes are inside its time, as in a user's run;
* ``batched`` (the default runner): a unit is a scenario, every controller through one
  vector env, as ``hypergym compare`` flies it;
* ``per-episode`` (``--per-episode``: one episode at a time through the scalar env): a unit
  is a scenario and one controller, the scenario's time the sum of its controllers'. A
  scenario's nominal and designs are cached in the process, so only its first controller
  pays them, as in one run of the whole scenario;
* after each unit its time and a digest of each controller's episode files are written
  atomically to ``benchmarks/results/compare_all.json`` (``compare_all_learned.json``);
  a run started again skips the units it holds. The units run in one process share its
  caches (a circle's profile serves every point of its eps sweep), as in one ``--all``
  run; a resumed run pays again the caches of the units before it, which the file records
  (``sessions``: the units timed in each process);
* ``--worker NAME`` shares the units among processes: each takes the next unit that no
  results file holds and no live process has claimed (an exclusive claim file naming its
  process, in ``compare_all.claims/``; a dead process's claim is taken over), and writes to
  ``compare_all.NAME.json``; ``--report`` merges every file. Each process pays the nominal
  and shared designs of the scenarios it touches, so ``n`` processes overstate the
  per-episode time by at most ``n - 1`` times the batched runner's (which includes them);
  and processes side by side share the machine's caches and memory bandwidth, which the
  closing figures measure by timing a few units again alone.

``--report`` prints the totals, the ratio on the scenarios timed both ways, any controller
whose episodes differ between the runners (there should be none) and the slowest
scenarios. The whole ``--all`` command of the batched runner is timed by the CLI itself
(``hypergym compare --all``), not here.
"""

from __future__ import annotations

import argparse
import hashlib
import os
import tempfile
import time
from pathlib import Path
from typing import Any

DESIGNED = ("tv-lqr", "gms", "gms-order0", "frozen-8", "frozen-4-nearest", "open-loop")
LEARNED = ("ppo", "ppo-residual")
GROUPS = {"designed": (DESIGNED, "compare_all"), "learned": (LEARNED, "compare_all_learned")}
"""Each group's controllers and the stem of its results files."""
RUNNERS = ("per-episode", "batched")
FOLDER = Path(__file__).parent / "results"
EPISODES = 20
"""Episodes per scenario and controller, as ``--all`` flies."""


def _digest(files: dict[str, bytes]) -> str:
    """SHA-256 of one controller's episode files, ``{seed: bytes}``, in seed order."""
    h = hashlib.sha256()
    for stem in sorted(files, key=int):
        h.update(stem.encode() + b"\0" + files[stem])
    return h.hexdigest()


def _digests(out: Path, scenario: str) -> dict[str, str]:
    """:func:`_digest` of each controller's episode files of ``scenario`` in ``out``."""
    root = out / "episodes" / scenario
    if not root.is_dir():  # every controller skipped (no policy for this scenario)
        return {}
    return {folder.name: _digest({f.stem: f.read_bytes() for f in folder.glob("*.json")})
            for folder in sorted(root.iterdir())}


def _load(path: Path, controllers: tuple[str, ...] = DESIGNED) -> dict[str, Any]:
    """The timings so far, or an empty record (a corrupt file is named and set aside)."""
    from controllers.files import CorruptFileError, read_json

    empty: dict[str, Any] = {"episodes": None, "controllers": list(controllers),
                             "runners": {r: {} for r in RUNNERS}, "sessions": []}
    if not path.exists():
        return empty
    try:
        data: dict[str, Any] = read_json(path, ("runners", "sessions"))
    except CorruptFileError as exc:
        aside = path.with_suffix(".corrupt.json")
        os.replace(path, aside)
        print(f"{exc}: moved to {aside}, starting again")
        return empty
    return data


def _scenarios(only: str | None = None) -> list[Any]:
    """The scenarios of ``--all``, each name once, the nonlinear ones last (module notes).

    ``only``: comma-separated shell patterns of the names to keep (all by default).
    """
    from fnmatch import fnmatch

    from controllers.compare.scenarios import scenarios

    main_sc, sweep = scenarios(full=True)
    seen: set[str] = set()
    out = []
    for sc in main_sc + sweep:
        keep = only is None or any(fnmatch(sc.name, p) for p in only.split(","))
        if keep and sc.name not in seen:
            seen.add(sc.name)
            out.append(sc)
    return sorted(out, key=lambda sc: sc.fidelity == "nonlinear")  # stable: the CLI's order


SPLIT = {"entry-lat-6dof": 5}
"""Seeds per per-episode unit of the scenarios whose units would outlast a working session
(``entry-lat-6dof``: about 100 s an episode, one controller's 20 episodes over half an
hour); their episode files are kept in the results, so that each controller's digest is
taken over all its seeds, as for a unit of all of them."""


def _units(runner: str, only: str | None, episodes: int,
           controllers: tuple[str, ...] = DESIGNED
           ) -> list[tuple[Any, tuple[str, ...], int, int]]:
    """The units of ``runner``: scenario, controllers, first seed, seeds (module notes).

    ``controllers``: the group's (a batched unit flies them all, a per-episode unit one).
    """
    if runner == "batched":
        return [(sc, controllers, 0, episodes) for sc in _scenarios(only)]
    out: list[tuple[Any, tuple[str, ...], int, int]] = []
    for sc in _scenarios(only):
        step = SPLIT.get(sc.name, episodes)
        out += [(sc, (c,), s0, min(step, episodes - s0)) for c in controllers
                for s0 in range(0, episodes, step)]
    return out


def _key(name: str, controllers: tuple[str, ...], seed0: int = 0, n: int = 0,
         episodes: int = 0, batched: bool = False) -> str:
    if batched:
        return name
    if n == episodes:
        return f"{name}/{controllers[0]}"
    return f"{name}/{controllers[0]}/seeds{seed0}-{seed0 + n - 1}"


def _claim(claims: Path, key: str) -> bool:
    """Claim unit ``key`` for this process, unless a live process holds it."""
    claims.mkdir(parents=True, exist_ok=True)
    f = claims / (key.replace("/", "__") + ".claim")
    for _ in range(2):
        try:
            fd = os.open(f, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            try:
                pid = int(f.read_text() or "0")
                os.kill(pid, 0)
            except (ProcessLookupError, ValueError):  # its process is gone: take it over
                f.unlink(missing_ok=True)
                continue
            except FileNotFoundError:
                continue
            return False
        with os.fdopen(fd, "w") as fh:
            fh.write(str(os.getpid()))
        return True
    return False


def run(runner: str, episodes: int, path: Path, only: str | None = None,
        shared: bool = False, controllers: tuple[str, ...] = DESIGNED,
        stem: str = "compare_all") -> None:
    """Time every unit not yet timed for ``runner``, saving after each one.

    ``shared``: take only the units no results file holds and no live process has claimed
    (``--worker``, module notes).
    """
    from tqdm import tqdm

    from controllers.compare.runner import run_comparison
    from controllers.files import atomic_write_json

    data = _load(path, controllers)
    if data["episodes"] not in (None, episodes):
        raise SystemExit(f"{path} holds timings of {data['episodes']} episodes, not "
                         f"{episodes}: move it aside to start again")
    data["episodes"] = episodes
    done: dict[str, Any] = data["runners"][runner]
    claims = path.parent / f"{stem}.claims"
    batched = runner == "batched"
    todo = [(sc, cs, s0, n) for sc, cs, s0, n in _units(runner, only, episodes, controllers)
            if _key(sc.name, cs, s0, n, episodes, batched) not in done]
    session: dict[str, Any] = {"runner": runner, "started": time.strftime("%Y-%m-%d %H:%M:%S"),
                               "file": path.name, "units": []}
    data["sessions"].append(session)
    bar = tqdm(todo, desc=runner, unit="unit")
    for sc, cs, s0, n in bar:
        key = _key(sc.name, cs, s0, n, episodes, batched)
        if shared and (key in _merged(path.parent, stem)["runners"][runner]
                       or not _claim(claims, key)):
            continue
        bar.set_postfix_str(key)
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            run_comparison([sc], Path(tmp) / "out", episodes=n, seed0=s0, controllers=cs,
                           progress=False, batch=batched)
            seconds = time.perf_counter() - t0
            unit: dict[str, Any] = {"scenario": sc.name, "seconds": seconds}
            if n == episodes:
                unit["digests"] = _digests(Path(tmp) / "out", sc.name)
            else:  # a chunk of seeds: its files, digested with the others' (_by_scenario)
                folder = Path(tmp) / "out" / "episodes" / sc.name / cs[0]
                unit["controller"] = cs[0]
                unit["episodes"] = episodes
                unit["files"] = {f.stem: f.read_text() for f in folder.glob("*.json")}
        done[key] = unit
        session["units"].append(key)
        atomic_write_json(path, data)
    report(_merged(path.parent, stem), controllers)


def _merged(folder: Path, stem: str) -> dict[str, Any]:
    """The units of every results file of a group in ``folder`` (``stem.json`` and the
    workers' ``stem.NAME.json``)."""
    data: dict[str, Any] = {"runners": {r: {} for r in RUNNERS}}
    paths = [folder / f"{stem}.json", *sorted(folder.glob(f"{stem}.*.json"))]
    for f in paths:
        if f.exists() and not f.name.endswith(".corrupt.json"):
            for r, units in _load(f)["runners"].items():
                data["runners"][r].update(units)
    return data


def _by_scenario(units: dict[str, Any], expected: dict[str, int]) -> dict[str, dict[str, Any]]:
    """Per scenario whose units are all timed: its seconds and controllers' digests.

    ``expected``: the number of units of each scenario (a controller without a policy for a
    scenario is skipped: its unit has no digest).

    The files of a controller's seed chunks are digested together once all its episodes are
    in, as :func:`_digests` digests a unit of all of them.
    """
    out: dict[str, dict[str, Any]] = {}
    files: dict[tuple[str, str], dict[str, str]] = {}
    wanted: dict[tuple[str, str], int] = {}
    for unit in units.values():
        entry = out.setdefault(unit["scenario"], {"seconds": 0.0, "digests": {}, "units": 0})
        entry["seconds"] += unit["seconds"]
        entry["units"] += 1
        entry["digests"].update(unit.get("digests", {}))
        if "files" in unit:
            pair = (unit["scenario"], unit["controller"])
            files.setdefault(pair, {}).update(unit["files"])
            wanted[pair] = unit["episodes"]
    for (name, controller), got in files.items():
        if len(got) == wanted[(name, controller)]:
            out[name]["digests"][controller] = _digest({k: v.encode() for k, v in got.items()})
    return {k: v for k, v in out.items() if v["units"] == expected.get(k)}


def _counts(runner: str, controllers: tuple[str, ...]) -> dict[str, int]:
    """The number of units of each scenario for ``runner``."""
    out: dict[str, int] = {}
    for sc, *_ in _units(runner, None, EPISODES, controllers):
        out[sc.name] = out.get(sc.name, 0) + 1
    return out


def _partial(units: dict[str, Any]) -> dict[str, tuple[float, int]]:
    """Per scenario, the seconds and number of the units timed so far."""
    out: dict[str, tuple[float, int]] = {}
    for unit in units.values():
        t, k = out.get(unit["scenario"], (0.0, 0))
        out[unit["scenario"]] = (t + unit["seconds"], k + 1)
    return out


def report(data: dict[str, Any], controllers: tuple[str, ...] = DESIGNED,
           plot: Path | None = None) -> None:
    """Print the totals and ratios (all, linear, nonlinear), any episodes that differ and the
    slowest scenarios; with ``plot``, draw every scenario's two times there (PNG)."""
    scs = _scenarios()
    names = [sc.name for sc in scs]
    nonlinear = {sc.name for sc in scs if sc.fidelity == "nonlinear"}
    per, bat = (_by_scenario(data["runners"][r], _counts(r, controllers)) for r in RUNNERS)
    for r, got in zip(RUNNERS, (per, bat), strict=True):
        total = sum(v["seconds"] for v in got.values())
        print(f"{r}: {len(got)}/{len(names)} scenarios complete, {total:.1f} s")
    both = [n for n in names if n in per and n in bat]
    if not both:
        return
    pairs = sorted({(n, c) for n in both for c in [*per[n]["digests"], *bat[n]["digests"]]})
    differ = [f"{n}/{c}" for n, c in pairs
              if per[n]["digests"].get(c) != bat[n]["digests"].get(c)]
    print(f"episodes differ between the runners for {len(differ)} of the {len(pairs)} "
          f"(scenario, controller) pairs flown: {differ}")
    for label, subset in (("all", both), ("linear", [n for n in both if n not in nonlinear]),
                          ("nonlinear", [n for n in both if n in nonlinear])):
        if subset:
            tp = sum(per[n]["seconds"] for n in subset)
            tb = sum(bat[n]["seconds"] for n in subset)
            print(f"{label}: {len(subset)} scenarios timed both ways, per-episode {tp:.1f} s, "
                  f"batched {tb:.1f} s, {tp / tb:.2f}x")
    partial = {n: u for n, u in _partial(data["runners"]["per-episode"]).items()
               if n not in per and n in bat}
    if partial and len(both) + len(partial) == len(names):
        # the missing units can only add to the per-episode time: a lower bound of the ratio
        tp = sum(per[n]["seconds"] for n in both) + sum(u[0] for u in partial.values())
        tb = sum(bat[n]["seconds"] for n in names)
        print(f"all of --all, the units not yet timed left out: per-episode at least "
              f"{tp:.1f} s, batched {tb:.1f} s, at least {tp / tb:.2f}x ("
              + ", ".join(f"{n}: {k} of its units, {t:.1f} s" for n, (t, k) in partial.items())
              + ")")
    for n in sorted(both, key=lambda n: -per[n]["seconds"])[:10]:
        print(f"  {n}: {per[n]['seconds']:.1f} s / {bat[n]['seconds']:.1f} s "
              f"({per[n]['seconds'] / bat[n]['seconds']:.1f}x)")
    if plot is not None:
        _plot(plot, both, per, bat, nonlinear)


def _plot(path: Path, names: list[str], per: dict[str, Any], bat: dict[str, Any],
          nonlinear: set[str]) -> None:
    """Each scenario's per-episode time against its batched time, log-log, with 10x and 20x."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    for label, pick, marker in (("linear (LTV)", False, "o"), ("nonlinear", True, "s")):
        sel = [n for n in names if (n in nonlinear) == pick]
        if sel:
            ax.scatter([bat[n]["seconds"] for n in sel], [per[n]["seconds"] for n in sel],
                       marker=marker, label=f"{label}: {len(sel)}", alpha=0.7)
    lo = min(bat[n]["seconds"] for n in names) / 1.5
    hi = max(bat[n]["seconds"] for n in names) * 1.5
    for ratio, style in ((1.0, ":"), (10.0, "--"), (20.0, "-")):
        ax.plot([lo, hi], [ratio * lo, ratio * hi], style, color="grey", lw=0.8)
        ax.annotate(f"{ratio:g}x", (hi, ratio * hi), fontsize=8, ha="right", va="bottom")
    ax.set(xscale="log", yscale="log", xlabel="batched (s)", ylabel="per-episode (s)",
           title="hypergym compare --all, designed controllers: time per scenario")
    ax.legend()
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    print(f"figure: {path}")


def main() -> None:
    """Parse the options and run or report."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runner", choices=RUNNERS)
    parser.add_argument("--group", choices=tuple(GROUPS), default="designed",
                        help="the designed controllers (default) or the learned ones")
    parser.add_argument("--episodes", type=int, default=EPISODES)
    parser.add_argument("--results", type=Path, default=None,
                        help="results file (default: benchmarks/results/compare_all.json for "
                             "the designed group, compare_all_learned.json for the learned "
                             "one; STEM.NAME.json with --worker)")
    parser.add_argument("--worker", default=None,
                        help="share the units with other processes run with their own "
                             "--worker names (module notes)")
    parser.add_argument("--only", default=None,
                        help="comma-separated shell patterns of scenario names (default: all)")
    parser.add_argument("--controllers", default=None,
                        help="comma-separated: the per-episode units of these of the group's "
                             "controllers only, e.g. to time a few units again alone "
                             "(default: all)")
    parser.add_argument("--report", action="store_true")
    parser.add_argument("--plot", type=Path, default=None,
                        help="with --report: draw each scenario's two times into this PNG")
    args = parser.parse_args()
    group, stem = GROUPS[args.group]
    if args.worker is not None and not args.worker.replace("-", "").isalnum():
        parser.error(f"--worker {args.worker!r}: letters, digits and dashes only")
    name = f"{stem}.json" if args.worker is None else f"{stem}.{args.worker}.json"
    path = args.results or FOLDER / name
    if args.report or args.runner is None:
        report(_merged(path.parent, stem), group, args.plot)
        return
    chosen = group if args.controllers is None else tuple(args.controllers.split(","))
    unknown = sorted(set(chosen) - set(group))
    if unknown:
        parser.error(f"--controllers: unknown {unknown}; choose from {list(group)}")
    if args.runner == "batched" and chosen != group:
        parser.error("--controllers is for per-episode units (a batched unit flies the group)")
    run(args.runner, args.episodes, path, args.only, shared=args.worker is not None,
        controllers=chosen, stem=stem)


if __name__ == "__main__":
    main()
