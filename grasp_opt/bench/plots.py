"""The report's figures (PNG, matplotlib's Agg backend): Dolan–Moré performance profiles and
accuracy against time. Solvers keep one colour and presets one line style (or marker) across
every figure."""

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
    fig, axes = plt.subplots(1, len(panels), figsize=(6.2 * len(panels), 4.4), squeeze=False)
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
    axes[0][-1].legend(fontsize=7, loc="lower right", ncol=2)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def accuracy_figure(path: Path, title: str, points: Mapping[tuple[str, str], Sequence[tuple[float, float]]],
                    solvers: Sequence[str], floor: float = 1e-17) -> Path:
    """Each run with an optimum: its wall time against its objective error (floored at ``floor``)."""
    plt = _pyplot()
    colours = _colours(solvers)
    fig, ax = plt.subplots(figsize=(7.2, 4.6))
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
    ax.legend(fontsize=7, ncol=2, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
