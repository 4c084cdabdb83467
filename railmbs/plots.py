"""Plots drawn like the published ones: bifurcation diagrams (stable solid, unstable dashed), root
loci and time histories. Matplotlib with the non-interactive Agg backend (no display needed)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

JUMP = 0.5  # a relative change of amplitude between neighbouring speeds above this is drawn as a jump


def _segments(v: np.ndarray, a: np.ndarray) -> list[slice]:
    """Index ranges of ``a`` over ascending ``v`` between jumps (neighbours whose amplitudes differ by
    more than :data:`JUMP` of the larger), so that a jump is not drawn as a line."""
    cuts = [k + 1 for k in range(len(a) - 1) if abs(a[k + 1] - a[k]) > JUMP * max(abs(a[k]), abs(a[k + 1]))]
    edges = [0, *cuts, len(a)]
    return [slice(i, j) for i, j in zip(edges[:-1], edges[1:], strict=True)]


def _stationary(ax, v: np.ndarray, stable: np.ndarray) -> None:
    """The stationary solution on the axis: solid where stable, dashed where not, with legend entries."""
    for k in range(len(v) - 1):
        ax.plot(v[k:k + 2], [0, 0], "k-" if stable[k] and stable[k + 1] else "k--", lw=1.5)
    ax.plot([], [], "k-", lw=1.5, label="stationary motion, stable")
    ax.plot([], [], "k--", lw=1.5, label="stationary motion, unstable")


def plot_bifurcation(diagram, path: str | Path, title: str = "") -> None:
    """Amplitude (mm) of the stable periodic branch found by runs and the stationary branch versus
    speed (m/s), over the scanned speeds: jumps between neighbouring speeds are not joined, the linear
    critical speed and v_n (the lowest speed at which the runs kept hunting) are marked."""
    fig, ax = plt.subplots(figsize=(7, 4))
    v, stable = np.asarray(diagram.stationary_speeds), np.asarray(diagram.stationary_stable)
    _stationary(ax, v, stable)
    if len(diagram.periodic_speeds):
        order = np.argsort(diagram.periodic_speeds)
        pv, pa = np.asarray(diagram.periodic_speeds)[order], np.asarray(diagram.periodic_amplitudes)[order] * 1e3
        for i, seg in enumerate(_segments(pv, pa)):
            ax.plot(pv[seg], pa[seg], "b-o", ms=3, label="hunting motion kept by runs" if i == 0 else None)
    vl = diagram.linear.v_linear
    if np.isfinite(vl):
        ax.axvline(vl, color="r", ls=":", label=f"linear critical speed {vl:.1f} m/s")
    vn = getattr(diagram.runs, "v_nonlinear", float("nan")) if diagram.runs is not None else float("nan")
    if np.isfinite(vn):
        ax.axvline(vn, color="g", ls="-.", label=f"v_n {vn:.1f} m/s (lowest speed still hunting)")
    if len(v):
        ax.set_xlim(v.min(), v.max())
    ax.set_xlabel("speed V (m/s)")
    ax.set_ylabel(f"amplitude of {diagram.observe} (mm)")
    ax.set_title(title or "bifurcation diagram")
    ax.legend(loc="upper left", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_branches(branches, path: str | Path, linear=None, title: str = "", observe: str = "") -> None:
    """Computed periodic branches: amplitude (mm) versus speed (m/s), stable orbits solid, unstable
    dashed, folds (triangles) and other bifurcations (squares) marked; with ``linear`` (a
    :class:`LinearStabilityResult`) the stationary branch on the axis and its Hopf points (circles)."""
    fig, ax = plt.subplots(figsize=(7, 4))
    if linear is not None:
        _stationary(ax, np.asarray(linear.speeds), linear.growth() <= 0)
        for i, h in enumerate(linear.hopf):
            ax.plot(h.speed, 0, "ro", ms=6, mfc="none", label="Hopf point" if i == 0 else None)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, br in enumerate(branches):
        col = colours[i % len(colours)]
        v, a, st = br.speeds, br.amplitudes * 1e3, br.stable
        ax.plot([], [], "-", color=col, label=br.name)
        for k in range(len(v) - 1):
            ax.plot(v[k:k + 2], a[k:k + 2], "-" if st[k] and st[k + 1] else "--", color=col, lw=1.5)
        for b in br.bifurcations:
            ax.plot(b.speed, b.amplitude * 1e3, "^" if b.kind == "fold" else "s", color=col, ms=7)
            ax.annotate(f"{b.kind} {b.speed:.2f}", (b.speed, b.amplitude * 1e3), fontsize=7,
                        xytext=(4, 4), textcoords="offset points")
    if branches:
        ax.plot([], [], "k-", lw=1.5, label="orbits: solid stable, dashed unstable")
        ax.plot([], [], "k^", ms=7, label="fold")
        if any(b.kind != "fold" for br in branches for b in br.bifurcations):
            ax.plot([], [], "ks", ms=7, label="other bifurcation")
    ax.set_xlabel("speed V (m/s)")
    ax.set_ylabel(f"amplitude {observe or 'of the observed coordinate'} (mm)")
    ax.set_title(title or "periodic branches")
    if branches or linear is not None:
        ax.legend(loc="upper left", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_root_locus(linear, path: str | Path, title: str = "") -> None:
    """Real part (1/s) of the least damped eigenvalues versus speed, and their frequencies (Hz)."""
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for V, ev in zip(linear.speeds, linear.eigenvalues, strict=True):
        sel = (np.abs(ev) > 1e-6) & (ev.imag >= 0)
        ev = ev[sel]
        ev = ev[np.argsort(-ev.real)][:6]
        a1.plot([V] * len(ev), ev.real, "k.", ms=3)
        a2.plot([V] * len(ev), ev.imag / (2 * np.pi), "k.", ms=3)
    a1.plot([], [], "k.", ms=3, label="eigenvalues (six least damped)")
    a1.axhline(0, color="r", lw=0.8, label="stability boundary Re = 0")
    for i, h in enumerate(linear.hopf):
        for a in (a1, a2):
            a.axvline(h.speed, color="g", ls=":", label=f"crossing at {h.speed:.1f} m/s" if i == 0 and a is a1
                      else None)
        a2.plot(h.speed, h.frequency, "go", ms=6, mfc="none")
    top = max(1.0, float(np.nanmax(np.clip(linear.growth(), -np.inf, None))) * 1.5)
    a1.set_ylim(-max(20.0, 4 * top), top)  # the crossings matter, not the strongly damped modes
    a1.set_ylabel("Re(lambda) (1/s)")
    a2.set_ylabel("frequency (Hz)")
    a2.set_xlabel("speed V (m/s)")
    a1.set_title(title or "root locus (six least damped eigenvalues)")
    a1.legend(loc="lower left", fontsize=8)
    for a in (a1, a2):
        a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_time_history(traj, path: str | Path, wheelsets: list[str] | None = None) -> None:
    """Lateral displacement (mm) and yaw (mrad) of each wheelset versus time (s)."""
    names = wheelsets or sorted({n.split(".")[0] for n in traj.names if "wheelset" in n or n.startswith("ws")})
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    for n in names:
        a1.plot(traj.t, traj[f"{n}.y"] * 1e3, lw=0.8, label=n)
        a2.plot(traj.t, traj[f"{n}.yaw"] * 1e3, lw=0.8, label=n)
    a1.set_ylabel("lateral y (mm)")
    a2.set_ylabel("yaw (mrad)")
    a2.set_xlabel("time (s)")
    a1.legend(fontsize=7)
    for a in (a1, a2):
        a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
