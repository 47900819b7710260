"""The eigenvalues of the upright bicycle against speed, in the style of Meijaard et al. 2007, Fig. 3."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from wip_pin.atomic import atomic_output
from wip_pin.bicycle.benchmark import CanonicalMatrices, CriticalSpeeds
from wip_pin.exceptions import OutputError

#: Vertical range of the plot [1/s], Fig. 3's.
EIGENVALUE_RANGE = (-10.0, 10.0)

#: File formats of the plots, by suffix.
PLOT_FORMATS = ("png", "svg", "pdf")


def check_plot_path(path: str | Path) -> str:
    """The plot format of ``path`` from its suffix.

    Raises:
        OutputError: Unless the suffix is one of :data:`PLOT_FORMATS`.
    """
    suffix = Path(path).suffix.lstrip(".").lower()
    if suffix not in PLOT_FORMATS:
        raise OutputError(str(path), f"unknown plot format '{suffix}': name a .png, .svg or .pdf file")
    return suffix


def eigenvalue_sweep(matrices: CanonicalMatrices, speeds: np.ndarray) -> np.ndarray:
    """Eigenvalues (n x 4, complex) [1/s] at each speed [m/s]."""
    return np.array([matrices.eigenvalues(float(v)) for v in speeds])


def write_eigenvalue_plot(
    path: str | Path, speeds: np.ndarray, values: np.ndarray, critical: CriticalSpeeds, title: str | None = None
) -> None:
    """Plot real parts (solid) and imaginary parts (dashed) of the eigenvalues against speed, to a PNG or SVG.

    The self-stable band (weave speed to capsize speed) is shaded.

    Args:
        path: Output file (its suffix picks the format), written atomically.
        speeds: Speeds (n,) [m/s].
        values: Eigenvalues (n x 4) [1/s], from :func:`eigenvalue_sweep`.
        critical: The critical speeds, for the band and its labels.
        title: Optional title.
    """
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.8), dpi=120)
    band = critical.self_stable
    if band is not None:
        ax.axvspan(band[0], band[1], color="0.88", label=f"self-stable {band[0]:.4f}-{band[1]:.4f} m/s")
    real = np.sort(values.real, axis=1)
    imag = np.abs(values.imag)
    for k in range(real.shape[1]):
        ax.plot(speeds, real[:, k], "k.", markersize=1.5, label="Re(λ)" if k == 0 else None)
    oscillating = imag.max(axis=1) > 0.0
    ax.plot(speeds[oscillating], imag.max(axis=1)[oscillating], ".", color="tab:blue", markersize=1.5, label="|Im(λ)|")
    ax.axhline(0.0, color="0.3", linewidth=0.6)
    for speed, name in ((critical.weave, "v_w"), (critical.capsize, "v_c")):
        if speed is not None:
            ax.axvline(speed, color="0.5", linestyle=":", linewidth=0.8)
            ax.annotate(name, (speed, EIGENVALUE_RANGE[0]), xytext=(3, 4), textcoords="offset points")
    ax.set_xlim(float(speeds[0]), float(speeds[-1]))
    ax.set_ylim(*EIGENVALUE_RANGE)
    ax.set_xlabel("speed v [m/s]")
    ax.set_ylabel("eigenvalues λ [1/s]")
    ax.set_title(title or "Whipple bicycle upright, eigenvalues vs speed (Meijaard 2007, Fig. 3)", fontsize=10)
    ax.legend(loc="upper right", fontsize=8, markerscale=6)
    fig.tight_layout()
    suffix = check_plot_path(path)
    with atomic_output(path) as stream:
        fig.savefig(stream, format=suffix)
    plt.close(fig)


def write_run_plot(
    path: str | Path, t: np.ndarray, moore_u: np.ndarray, speed: float, title: str | None = None
) -> None:
    """Roll rate, steer rate and forward speed against time (the style of Meijaard et al. 2007, Fig. 4).

    Args:
        path: Output file (PNG or SVG by suffix), written atomically.
        t: Times (k,) [s].
        moore_u: Moore's rates (k x 8): u4 roll rate, u7 steer rate [rad/s].
        speed: The run's initial forward speed [m/s] (title).
        title: Optional title.
    """
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=120)
    ax.plot(t, moore_u[:, 3], "k--", label="roll rate u4")
    ax.plot(t, moore_u[:, 6], "k:", label="steer rate u7")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("angular rate [rad/s]")
    ax.axhline(0.0, color="0.6", linewidth=0.6)
    ax.set_xlim(float(t[0]), float(t[-1]))
    ax.set_title(title or f"Whipple bicycle, uncontrolled run from {speed:g} m/s", fontsize=10)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    suffix = check_plot_path(path)
    with atomic_output(path) as stream:
        fig.savefig(stream, format=suffix)
    plt.close(fig)
