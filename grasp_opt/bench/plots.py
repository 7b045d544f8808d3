"""The report's figures (PNG, matplotlib's Agg backend): Dolan–Moré performance profiles and
accuracy against time. Solvers keep one colour and presets one line style (or marker) across
every figure. Legends stand below the axes (matplotlib's constrained layout makes room), so they
never cover a curve."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from .stats import profile

_LINES = {"default": "-", "high": "--", "low": ":"}
_MARKERS = {"default": "o", "high": "^", "low": "v"}


def _colours(solvers: Sequence[str]) -> dict[str, object]:
    import matplotlib

    cmap = matplotlib.colormaps["tab10"]
    return {s: cmap(i % 10) for i, s in enumerate(solvers)}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def profile_figure(path: Path, title: str, panels: Sequence[tuple[str, Mapping[tuple[str, str], Sequence[float]]]],
                   solvers: Sequence[str]) -> Path:
    """One panel per (label, ratios by (solver, preset)): rho(tau) against tau, log x axis."""
    plt = _pyplot()
    colours = _colours(solvers)
    fig, axes = plt.subplots(1, len(panels), figsize=(6.2 * len(panels), 4.4 + 0.18 * _legend_rows(panels[0][1], len(panels))),
                             squeeze=False, layout="constrained")
    for ax, (label, ratios) in zip(axes[0], panels, strict=True):
        finite = [r for rs in ratios.values() for r in rs if math.isfinite(r)]
        top = max(max(finite, default=1.0), 1.0) * 1.5
        taus = np.logspace(0.0, math.log10(max(top, 2.0)), 300)
        for (solver, preset), rs in ratios.items():
            ax.step(taus, profile(rs, taus), where="post", color=colours.get(solver), linestyle=_LINES.get(preset, "-"),
                    label=f"{solver}/{preset}", linewidth=1.4)
        ax.set_xscale("log")
        ax.set_ylim(-0.02, 1.02)
        ax.set_xlabel("tau: time / best time on the problem")
        ax.set_ylabel("fraction of problems within tau")
        ax.set_title(label, fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
    handles, labels = axes[0][0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="outside lower center", ncol=_legend_columns(len(handles), len(panels)), fontsize=8)
    fig.suptitle(title, fontsize=11)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def accuracy_figure(path: Path, title: str, points: Mapping[tuple[str, str], Sequence[tuple[float, float]]],
                    solvers: Sequence[str], floor: float = 1e-17) -> Path:
    """Each run with an optimum: its wall time against its objective error (floored at ``floor``)."""
    plt = _pyplot()
    colours = _colours(solvers)
    fig, ax = plt.subplots(figsize=(7.2, 4.6 + 0.18 * _legend_rows(points, 1)), layout="constrained")
    for (solver, preset), pts in points.items():
        if not pts:
            continue
        t, e = np.array(pts, dtype=float).T
        ax.scatter(t, np.maximum(e, floor), s=14, alpha=0.6, color=colours.get(solver), marker=_MARKERS.get(preset, "o"),
                   label=f"{solver}/{preset}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time per run (s)")
    ax.set_ylabel(f"objective error vs reference (floored at {floor:g})")
    ax.set_title(title, fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="outside lower center", ncol=_legend_columns(len(handles), 1), fontsize=8)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _legend_columns(entries: int, panels: int) -> int:
    """Legend columns below the figure: about three per panel's width."""
    return max(1, min(entries, 3 * panels))


def _legend_rows(curves: Mapping[object, object], panels: int) -> int:
    return math.ceil(len(curves) / _legend_columns(max(len(curves), 1), panels))
