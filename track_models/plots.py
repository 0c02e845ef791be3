"""Figures of track results: receptance magnitude and phase against frequency (as the paper's Fig. 5),
and the one way track figures are written (`save_figure`: atomically, no half-written image left).

Uses matplotlib's object-oriented `Figure` (no pyplot state, no backend switch), so it works on headless
machines and in tests.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

__all__ = ["plot_receptance", "save_figure"]


def save_figure(fig, path) -> Path:
    """Write a matplotlib figure to `path` (format from the suffix), creating parent folders.

    The image is written under a temporary name and renamed, so a failed write leaves no file with
    the final name. Returns the path.
    """
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".partial" + out.suffix)
    try:
        fig.savefig(tmp, dpi=120)
        tmp.replace(out)
    finally:
        tmp.unlink(missing_ok=True)
    return out


def plot_receptance(freqs, curves: Mapping[str, np.ndarray], path, title: str | None = None) -> Path:
    """Plot |U| (log scale) and phase of receptance curves against frequency and save the figure.

    Parameters
    ----------
    freqs : array_like  Frequencies [Hz], shared by all curves.
    curves : Mapping[str, ndarray]  Label -> complex receptance [m/N], each of len(freqs).
    path : str or Path  Output image file (format from the suffix, e.g. .png); parent folders are created.
    title : str or None  Figure title.

    Returns
    -------
    Path  The written file.

    Raises
    ------
    ValueError  No curves, a curve of the wrong length, non-finite values, or non-finite frequencies.
    """
    from matplotlib.figure import Figure

    f = np.asarray(freqs, dtype=float)
    if f.ndim != 1 or f.size == 0 or not np.all(np.isfinite(f)):
        raise ValueError(
            f"freqs must be a non-empty 1-D array of finite frequencies [Hz], got shape {f.shape}"
        )
    if not curves:
        raise ValueError("curves must contain at least one receptance curve")
    checked = {}
    for label, values in curves.items():
        u = np.asarray(values, dtype=complex)
        if u.shape != f.shape:
            raise ValueError(
                f"curve {label!r} has shape {u.shape}, expected {f.shape} (one value per frequency)"
            )
        if not np.all(np.isfinite(u)):
            raise ValueError(f"curve {label!r} contains non-finite values")
        checked[label] = u
    fig = Figure(figsize=(7.0, 6.0))
    ax_mag, ax_phase = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    for label, u in checked.items():
        ax_mag.semilogy(f, np.abs(u), label=label)
        ax_phase.plot(f, np.degrees(np.angle(u)), label=label)
    ax_mag.set_ylabel("|U| [m/N]")
    ax_mag.grid(True, which="both", alpha=0.3)
    ax_mag.legend(fontsize="small")
    ax_phase.set_ylabel("phase [deg]")
    ax_phase.set_xlabel("frequency [Hz]")
    ax_phase.set_ylim(-180.0, 180.0)
    ax_phase.set_yticks(np.linspace(-180, 180, 5))
    ax_phase.grid(True, alpha=0.3)
    if title:
        ax_mag.set_title(title)
    ax_mag.set_xlim(float(f.min()), float(f.max()) if f.max() > f.min() else float(f.min()) + 1.0)
    fig.tight_layout()
    return save_figure(fig, path)
