"""Figures of a UQ run: the distribution of the quantity (histogram of the evaluations, with the
chaos surrogate's density), Sobol indices as bars, and the quantity against each parameter."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(plt, fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_distribution(res, spec, table, path: Path) -> Path:
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.5, 4))
    label = f"{spec.quantity} (m/s)"
    vals = table["value"].to_numpy(float) if len(table) else np.array([])
    vals = vals[np.isfinite(vals)]
    if getattr(res, "expansion", None) is not None:
        from scipy.stats import gaussian_kde

        s = res.sample(100_000, spec.seed)
        if np.ptp(s) > 0:
            grid = np.linspace(s.min(), s.max(), 300)
            ax.plot(grid, gaussian_kde(s)(grid), "C1-", label=f"chaos surrogate (order {res.order}) PDF")
    if vals.size:
        # the evaluations as a histogram of counts (a density of a few dozen points would read as a
        # smooth distribution) on its own axis, and each value as a tick on the speed axis
        counts = ax.twinx() if getattr(res, "expansion", None) is not None else ax
        bins = int(np.clip(np.ceil(np.sqrt(vals.size)), 5, 40))
        counts.hist(vals, bins=bins, alpha=0.4, color="C0", label=f"model evaluations ({vals.size}), counts")
        counts.plot(vals, np.zeros_like(vals), "|", color="C0", ms=10)
        counts.set_ylabel("evaluations per bin")
        if counts is not ax:
            counts.legend(loc="upper right", fontsize=8)
    ax.set_xlabel(label)
    if getattr(res, "expansion", None) is not None:
        ax.set_ylabel("surrogate probability density (s/m)")
    ax.set_title(f"{spec.name}: {spec.method}")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper left", fontsize=8)
    return _save(plt, fig, path)


def plot_sobol(res, spec, path: Path) -> Path:
    plt = _plt()
    first = res.sobol_first if hasattr(res, "sobol_first") else res.first
    total = res.sobol_total if hasattr(res, "sobol_total") else res.total
    names = list(first)
    x = np.arange(len(names))
    fig, ax = plt.subplots(figsize=(6.5, 4))
    ax.bar(x - 0.2, [first[n] for n in names], 0.4, label="first order")
    ax.bar(x + 0.2, [total[n] for n in names], 0.4, label="total")
    ax.set_xticks(x)
    ax.set_xticklabels(names, rotation=20, fontsize=8)
    ax.set_ylabel(f"Sobol index of {spec.quantity} (-)")
    ax.set_ylim(0, 1.05)
    ax.legend(fontsize=8)
    return _save(plt, fig, path)


def plot_parameters(table, spec, path: Path) -> Path:
    plt = _plt()
    names = [p.name for p in spec.parameters]
    fig, axes = plt.subplots(1, len(names), figsize=(3.2 * len(names), 3.4), squeeze=False)
    for ax, n, p in zip(axes[0], names, spec.parameters, strict=True):
        if len(table):
            ok = np.isfinite(table["value"].to_numpy(float))
            ax.plot(table[n][ok], table["value"][ok], "o", ms=3)
            ax.plot(table[n][~ok], np.full((~ok).sum(), np.nan), "x")
        ax.ticklabel_format(axis="x", style="sci", scilimits=(-3, 4), useOffset=False)
        ax.xaxis.get_offset_text().set_fontsize(7)
        ax.xaxis.set_label_coords(0.5, -0.22)  # below the exponent, which sits at the axis' right end
        ax.set_xlabel(f"{n} ({p.unit})" if p.unit else n, fontsize=8)
        ax.set_ylabel(f"{spec.quantity} (m/s)", fontsize=8)
    return _save(plt, fig, path)
