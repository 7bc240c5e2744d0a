"""Figure 2: one run per method, drawn as the paper draws it.

Per method, a row of two panels: on the left the final real graph (robots, links, the
central node starred, and every other robot's uncertainty region as a dotted circle, the
smallest ball of the region the central node would estimate; a 3-D team is drawn in its
x-y projection); on the right the number of links over time in the real graph E_r and in
the central node's graph E, the stressed links E_s (cost > 0), and the bound as a red
dotted line (see :func:`stressed_bound`). Also written: one PNG per method and the
per-step series as CSV.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # files only: never a window, and safe in worker processes

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.patches import Circle

__all__ = ["plot_run", "stressed_bound", "write_figures"]

_SERIES = ("real_links", "central_links", "stressed_links", "cost", "broken_links", "diameter",
           "central_node")  # fmt: skip


def stressed_bound(config: Mapping[str, Any]) -> tuple[float, str]:
    """The bound drawn over the stressed-link count, and its legend label.

    With a finite budget C it is the number of fully stressed links (each costing
    ``c_max R (1 - rho_m)`` per step) the budget ``C - delta`` can pay for; with no budget
    (the default) it is ``N - 1``, the number of links of a spanning tree: the fewest
    links a connected team can keep, so more stressed links than that means links that
    could have been dropped were kept under stress.

    Examples
    --------
    >>> stressed_bound({"n_robots": 20, "budget": "inf"})
    (19.0, 'N - 1 = 19 (spanning tree)')
    >>> stressed_bound({"n_robots": 20, "budget": 1.0, "budget_margin": 0.0, "c_max": 0.1,
    ...                 "communication_radius": 10.0, "rho_m": 0.5})
    (2.0, 'budget / max link cost = 2')
    """
    budget = config.get("budget", "inf")
    budget = math.inf if budget in ("inf", None) else float(budget)
    if math.isfinite(budget):
        full = config["c_max"] * config["communication_radius"] * (1.0 - config["rho_m"])
        count = math.floor(max(budget - config.get("budget_margin", 0.0), 0.0) / full)
        return float(count), f"budget / max link cost = {count}"
    n = int(config["n_robots"])
    return float(n - 1), f"N - 1 = {n - 1} (spanning tree)"


def _graph_panel(ax: Axes, result: Mapping[str, Any]) -> None:
    final = result["final"]
    pos = np.asarray(final["positions"], dtype=float)[:, :2]
    centres = np.asarray(final["region_centres"], dtype=float)[:, :2]
    radii = np.asarray(final["region_radii"], dtype=float)
    central = int(final["central_node"])
    for i, j in final["links"]:
        ax.plot(pos[[i, j], 0], pos[[i, j], 1], color="0.45", linewidth=0.9, zorder=1)
    for k, (centre, radius) in enumerate(zip(centres, radii, strict=True)):
        if k != central and radius > 0:
            ax.add_patch(Circle(tuple(centre), radius, fill=False, linestyle=":",
                                edgecolor="tab:blue", linewidth=0.8))  # fmt: skip
    others = np.arange(len(pos)) != central
    ax.scatter(pos[others, 0], pos[others, 1], s=18, color="tab:blue", zorder=2)
    ax.scatter(pos[central, 0], pos[central, 1], s=180, marker="*", color="tab:red", zorder=3,
               label=f"central node {central}")  # fmt: skip
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(loc="best", fontsize=7)


def _series_panel(ax: Axes, result: Mapping[str, Any], config: Mapping[str, Any]) -> None:
    metrics = result["metrics"]
    steps = np.arange(len(metrics["real_links"]))
    ax.plot(steps, metrics["central_links"], label="links, central node's graph E", linewidth=1.2)
    ax.plot(steps, metrics["real_links"], label="links, real graph E_r", linewidth=1.0,
            linestyle="--")  # fmt: skip
    ax.plot(steps, metrics["stressed_links"], label="stressed links E_s", linewidth=1.0)
    bound, label = stressed_bound(config)
    # drawn under the counts: a spanning tree's link count sits exactly on it
    ax.axhline(bound, color="red", linestyle=":", linewidth=1.2, label=label, zorder=0)
    ax.set_ylim(bottom=0)
    ax.set_xlabel("step")
    ax.set_ylabel("links")
    ax.legend(loc="best", fontsize=7)


def plot_run(axes: Sequence[Axes], result: Mapping[str, Any], config: Mapping[str, Any]) -> None:
    """Draw one run (a :meth:`sim.result.RunResult.to_dict`) on a pair of axes.

    Examples
    --------
    >>> result = {"final": {"positions": [[0, 0], [1, 0]], "links": [[0, 1]],
    ...     "central_node": 0, "region_centres": [[0, 0], [1, 0]], "region_radii": [0, .3]},
    ...     "metrics": {"real_links": [1, 1], "central_links": [1, 1], "stressed_links": [0, 1]}}
    >>> fig, axes = plt.subplots(1, 2)
    >>> plot_run(axes, result, {"n_robots": 2, "budget": "inf"}); plt.close(fig)
    """
    _graph_panel(axes[0], result)
    _series_panel(axes[1], result, config)


def _title(method: str, result: Mapping[str, Any]) -> str:
    summary = result.get("summary", {})
    cost = summary.get("cumulative_cost")
    broken = summary.get("total_broken")
    text = f"Method {method}"
    if cost is not None:
        text += f": C = {cost:.1f}, broken links {broken}"
    return text


def _write_series(path: Path, methods: Sequence[str], results: Sequence[Mapping[str, Any]]) -> None:
    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh)
        writer.writerow(["method", "step", *_SERIES])
        for method, result in zip(methods, results, strict=True):
            columns = [result["metrics"][name] for name in _SERIES]
            for step, values in enumerate(zip(*columns, strict=True)):
                writer.writerow([method, step, *values])


def write_figures(
    out: Path,
    methods: Sequence[str],
    results: Sequence[Mapping[str, Any]],
    configs: Mapping[Any, Mapping[str, Any]],
) -> list[Path]:
    """Write ``figure2.png`` (every method), ``figure2_<method>.png`` and the series CSV,
    and remove the ``figure2_<method>.png`` of any other method (an earlier run's).

    ``results`` are :meth:`sim.result.RunResult.to_dict` outputs, one per method (in the
    order of ``methods``); the configuration drawn for the bound is each result's own.
    """
    out.mkdir(parents=True, exist_ok=True)
    files: list[Path] = []
    default = next(iter(configs.values()))
    fig, grid = plt.subplots(len(methods), 2, figsize=(11, 3.6 * len(methods)), squeeze=False)
    for row, (method, result) in zip(grid, zip(methods, results, strict=True), strict=True):
        plot_run(row, result, result.get("config") or default)
        row[0].set_title(_title(method, result), fontsize=9)
    fig.tight_layout()
    files.append(out / "figure2.png")
    fig.savefig(files[-1], dpi=110)
    plt.close(fig)
    for method, result in zip(methods, results, strict=True):
        fig, row = plt.subplots(1, 2, figsize=(11, 4))
        plot_run(row, result, result.get("config") or default)
        row[0].set_title(_title(method, result), fontsize=9)
        fig.tight_layout()
        files.append(out / f"figure2_{method}.png")
        fig.savefig(files[-1], dpi=110)
        plt.close(fig)
    files.append(out / "figure2_series.csv")
    _write_series(files[-1], methods, results)
    # a method of an earlier run into the same folder but not of this one would otherwise
    # leave its panel beside this run's, as if it belonged to it
    from topoctl.study import METHODS

    for method in set(METHODS) - set(methods):
        (out / f"figure2_{method}.png").unlink(missing_ok=True)
    return files
