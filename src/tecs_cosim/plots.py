"""Plots of results (degrees and feet appear only here, for the reader)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plot_plant_run(result, path: Path, title: str) -> None:
    """Altitude, airspeed, angles, thrust and controls of a single-plant run."""
    t = result["time"]
    fig, axes = plt.subplots(3, 2, figsize=(11, 8), sharex=True)
    panels = [
        ("altitude", "altitude [m]", 1.0),
        ("true_airspeed", "true airspeed [m/s]", 1.0),
        ("angle_of_attack", "angle of attack [deg]", np.degrees(1.0)),
        ("flight_path_angle", "flight path angle [deg]", np.degrees(1.0)),
        ("thrust", "thrust [N]", 1.0),
        ("elevator", "elevator [deg]", np.degrees(1.0)),
    ]
    for ax, (name, label, scale) in zip(axes.flat, panels):
        ax.plot(t, result[name] * scale)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        ax.ticklabel_format(useOffset=False, axis="y")
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
