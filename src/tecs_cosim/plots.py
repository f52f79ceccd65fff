"""Plots of results (degrees and feet appear only here, for the reader)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _finish(fig, path: Path, title: str, dpi: int = 110, xlabel_axes=()) -> None:
    """Label the bottom axes with time, title the figure, write it and free it."""
    for ax in xlabel_axes:
        ax.set_xlabel("time [s]")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)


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
    _finish(fig, path, title, xlabel_axes=axes[-1])


def _shade(ax, t, mask, color, label):
    """Shade the time intervals where mask is true."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(int), [0]])))
    for k, (a, b) in enumerate(zip(edges[::2], edges[1::2])):
        ax.axvspan(t[a], t[min(b, len(t) - 1)], color=color, alpha=0.18, lw=0, label=label if k == 0 else None)


def _energy_rates(result):
    g = 9.80665
    accel = result["aircraft.airspeed_rate"] / g
    gamma = result["aircraft.flight_path_angle"]
    return accel + gamma, accel - gamma


def plot_step(result, path: Path, title: str) -> None:
    """Paper Fig. 4: airspeed, altitude, energy rates, throttle and elevator of a tuning step."""
    plot_steps({"": result}, path, title)


def plot_steps(results: dict, path: Path, title: str) -> None:
    """Paper Fig. 4 of one tuning step flown several ways (label -> result; one unlabelled result:
    the plot of `plot_step`), overlaid: the setpoint of the first, then each result's airspeed,
    altitude, energy rates, throttle and elevator."""
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    first = next(iter(results.values()))
    for ax, name in ((axes[0, 0], "airspeed"), (axes[0, 1], "altitude")):
        ax.plot(first["time"], first[f"setpoints.{name}_setpoint"], "k--", lw=0.8, label="setpoint")
    ax_elevator = axes[1, 1].twinx()
    for k, (label, result) in enumerate(results.items()):
        t, suffix = result["time"], f" ({label})" if label else ""
        solid, dashed = {"color": f"C{2 * k}"}, {"color": f"C{2 * k + 1}"}
        e_dot, l_dot = _energy_rates(result)
        axes[0, 0].plot(t, result["aircraft.true_airspeed"], label=f"V{suffix}", **solid)
        axes[0, 1].plot(t, result["aircraft.altitude"], label=f"h{suffix}", **solid)
        axes[1, 0].plot(t, e_dot, label=f"Ė = V̇/g + γ{suffix}", **solid)
        axes[1, 0].plot(t, l_dot, label=f"L̇ = V̇/g - γ{suffix}", **dashed)
        axes[1, 1].plot(t, result["aircraft.throttle"], label=f"throttle [1]{suffix}", **solid)
        elevator = np.degrees(result["aircraft.elevator"])
        ax_elevator.plot(t, elevator, ls=":" if label else "-", label=f"elevator [deg]{suffix}", **dashed)
    axes[0, 0].set_ylabel("true airspeed [m/s]")
    axes[0, 1].set_ylabel("altitude [m]")
    axes[1, 0].set_ylabel("specific energy rates [1]")
    axes[1, 1].set_ylabel("throttle [1]")
    ax_elevator.set_ylabel("elevator [deg]")
    ax_elevator.legend(loc="lower right", fontsize=8)
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
        ax.ticklabel_format(useOffset=False, axis="y")
    _finish(fig, path, title, xlabel_axes=axes[-1])


def plot_climb(result, envelope: dict, path: Path, title: str) -> None:
    """Paper Figs. 5 and 6: the climb over the plant's flight envelope, coloured by rate of climb;
    the energy states over the climb."""
    t, h, v = result["time"], result["aircraft.altitude"], result["aircraft.true_airspeed"]
    fig, (ax, ax_e) = plt.subplots(1, 2, figsize=(13, 6))
    alt = np.asarray(envelope["altitudes"])
    ax.plot(envelope["stall"], alt, "k-", label=f"1-g stall, {envelope['mass']:.0f} kg")
    ax.plot(envelope["mmo"], alt, "k--", label="M_MO = 0.72")
    ax.axhline(envelope["ceiling"], color="k", ls=":", label=f"service ceiling {envelope['ceiling']:.0f} m")
    points = ax.scatter(v, h, c=result["aircraft.climb_rate"], s=3, cmap="viridis")
    fig.colorbar(points, ax=ax, label="rate of climb [m/s]")
    ax.set_xlabel("true airspeed [m/s]")
    ax.set_ylabel("altitude [m]")
    ax.set_title("climb over the flight envelope (Fig. 5)")
    ax.legend(loc="lower right", fontsize=8)
    ax.grid(True, alpha=0.3)
    g = 9.80665
    kinetic = v**2 / (2 * g)
    ax_e.plot(t, h + kinetic, label="total energy height h + V²/2g [m]")
    ax_e.plot(t, h, label="potential: h [m]")
    ax_e.plot(t, kinetic, label="kinetic: V²/2g [m]")
    ax_e.set_xlabel("time [s]")
    ax_e.set_ylabel("energy height [m]")
    ax_m = ax_e.twinx()
    ax_m.plot(t, result["aircraft.mass"], color="C4", label="mass [kg]")
    ax_m.set_ylabel("mass [kg]", color="C4")
    ax_e.set_title("energy states (Fig. 6)")
    ax_e.legend(loc="center right", fontsize=8)
    ax_e.grid(True, alpha=0.3)
    _finish(fig, path, title)


def plot_resilience(result, path: Path, title: str) -> None:
    """Paper Fig. 7: the anomalous setpoint sequence, thrust saturation and priority modes shaded."""
    t = result["time"]
    limited = result["autopilot.thrust_limited"] > 0.5
    prio = result["autopilot.control_priority"]
    fig, axes = plt.subplots(4, 1, figsize=(11, 10), sharex=True)
    axes[0].plot(t, result["aircraft.true_airspeed"], label="V")
    axes[0].plot(t, result["setpoints.airspeed_setpoint"], "--", label="setpoint")
    axes[0].plot(t, result["autopilot.airspeed_command"], ":", label="protected command")
    axes[0].set_ylabel("true airspeed [m/s]")
    axes[1].plot(t, result["aircraft.altitude"], label="h")
    axes[1].plot(t, result["setpoints.altitude_setpoint"], "--", label="setpoint")
    axes[1].set_ylabel("altitude [m]")
    axes[2].plot(t, result["aircraft.thrust"] / result["aircraft.max_thrust"], label="T / T_max")
    axes[2].plot(t, result["aircraft.throttle"], ":", label="throttle")
    axes[2].set_ylabel("thrust [1]")
    axes[3].plot(t, np.degrees(result["aircraft.flight_path_angle"]), label="γ")
    axes[3].plot(t, np.degrees(result["autopilot.flight_path_angle_command"]), "--", label="γ_c")
    axes[3].set_ylabel("flight path angle [deg]")
    for ax in axes:
        _shade(ax, t, limited, "0.5", "thrust limited")
        _shade(ax, t, prio == 1, "C1", "SoECP")
        _shade(ax, t, prio == 2, "C2", "PoECP")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
        ax.ticklabel_format(useOffset=False, axis="y")
    axes[-1].set_xlabel("time [s]")
    _finish(fig, path, title)


def plot_generic(result, path: Path, title: str, most: int = 12) -> None:
    """Any SSP's results: the first `most` output columns against time."""
    names = [n for n in result.names[1:] if np.ptp(result[n]) > 0][:most] or result.names[1 : most + 1]
    rows = (len(names) + 2) // 3
    fig, axes = plt.subplots(rows, 3, figsize=(13, 2.6 * rows), sharex=True, squeeze=False)
    for ax, name in zip(axes.flat, names):
        ax.plot(result["time"], result[name])
        ax.set_title(name, fontsize=9)
        ax.grid(True, alpha=0.3)
    for ax in axes.flat[len(names) :]:
        ax.set_visible(False)
    _finish(fig, path, title, dpi=100)
