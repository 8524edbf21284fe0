"""The Markdown results table of an RL evaluation: one row per family, algorithm and condition."""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

from controllers.rl.stats import CostRatioSummary

__all__ = ["CONDITIONS", "TableRow", "markdown_table"]

CONDITIONS = ("clean", "disturbed")
"""Evaluation conditions: without, and with, turbulence and sensor noise."""

_HEADER = ("family", "algorithm", "condition", "IQM cost/TV-LQR", "CI low", "CI high",
           "seeds", "episodes", "divergences")


@dataclass(frozen=True)
class TableRow:
    """One line of the results table.

    Attributes
    ----------
    family : str
        Environment family (e.g. ``"reentry-pitch"``).
    algorithm : str
        Algorithm (e.g. ``"PPO"``).
    condition : str
        One of :data:`CONDITIONS`.
    iqm, ci_low, ci_high : float
        IQM over seeds of cost/TV-LQR and its interval (dimensionless; ``inf`` allowed).
    n_seeds : int
        Training seeds.
    n_episodes : int
        Evaluation episodes over all seeds, diverged ones included.
    divergences : int
        Diverged episodes over all seeds.
    """

    family: str
    algorithm: str
    condition: str
    iqm: float
    ci_low: float
    ci_high: float
    n_seeds: int
    n_episodes: int
    divergences: int

    def __post_init__(self) -> None:
        if self.condition not in CONDITIONS:
            raise ValueError(f"condition must be one of {CONDITIONS}, got {self.condition!r}")
        for name in ("iqm", "ci_low", "ci_high"):
            if math.isnan(getattr(self, name)):
                raise ValueError(f"{name} is NaN")
        if not self.ci_low <= self.ci_high:  # a percentile interval may exclude the IQM
            raise ValueError(f"ci_low = {self.ci_low!r} above ci_high = {self.ci_high!r}")
        if not 0 <= self.divergences <= self.n_episodes:
            raise ValueError(f"divergences = {self.divergences} outside [0, n_episodes = "
                             f"{self.n_episodes}]")

    @classmethod
    def from_summary(cls, family: str, algorithm: str, condition: str,
                     summary: CostRatioSummary) -> TableRow:
        """The row of an :func:`~controllers.rl.stats.aggregate_cost_ratio` result."""
        ci = summary.ci
        return cls(family, algorithm, condition, ci.point, ci.low, ci.high, summary.n_seeds,
                   summary.n_episodes, summary.divergences)


def _number(x: float, digits: int) -> str:
    return "∞" if x == math.inf else f"{x:.{digits}g}"


def _text(s: str) -> str:
    return s.replace("|", "\\|").replace("\n", " ")


def markdown_table(rows: Iterable[TableRow], digits: int = 4) -> str:
    """A GitHub-flavoured Markdown table of the rows, in their order.

    Parameters
    ----------
    rows : iterable of TableRow
        The lines.
    digits : int
        Significant digits of the IQM and bounds (4 tells 1.003 from 1.03 near the optimum).

    Returns
    -------
    str
        Header, alignment line (numbers right-aligned) and one line per row, ending in a
        newline; infinite values print as ``∞`` and ``|`` in names is escaped.

    Examples
    --------
    >>> row = TableRow("reentry-pitch", "PPO", "clean", 1.0234, 1.01, 1.05, 10, 200, 1)
    >>> print(markdown_table([row]), end="")
    | family | algorithm | condition | IQM cost/TV-LQR | CI low | CI high | seeds | episodes | divergences |
    |---|---|---|---:|---:|---:|---:|---:|---:|
    | reentry-pitch | PPO | clean | 1.023 | 1.01 | 1.05 | 10 | 200 | 1 |
    """  # noqa: E501
    lines = ["| " + " | ".join(_HEADER) + " |", "|---|---|---|" + "---:|" * 6]
    for r in rows:
        cells = [_text(r.family), _text(r.algorithm), r.condition, _number(r.iqm, digits),
                 _number(r.ci_low, digits), _number(r.ci_high, digits), str(r.n_seeds),
                 str(r.n_episodes), str(r.divergences)]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
