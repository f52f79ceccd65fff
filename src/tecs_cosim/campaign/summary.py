"""A campaign's summary: counts, failures grouped by cause, and per requirement figure how many cases
pass and the worst case; the paper's two requirements met together."""

from __future__ import annotations

import math
import re

import numpy as np

from ..scenarios import SCENARIOS

SUMMARY = "summary.json"
# the paper's two requirements: (scenario, figure) of the worst deviation of the held variable
PAPER_REQUIREMENTS = (
    ("airspeed-step", "worst_altitude_deviation_from_trim"),
    ("altitude-step", "worst_airspeed_deviation_from_trim"),
)


def where(row: dict) -> str:
    """The case's point in words: altitude, airspeed, Mach, mass and parameters."""
    parts = []
    if "altitude" in row:
        parts.append(f"{row['altitude']:.0f} m")
    if "airspeed" in row:
        parts.append(f"{row['airspeed']:.1f} m/s" + (f" (Mach {row['mach']:.3f})" if "mach" in row else ""))
    if "mass" in row:
        parts.append(f"{row['mass']:.0f} kg")
    results = tuple(f"{s}." for s in SCENARIOS)  # a scenario's columns, not a parameter axis
    axes = [k for k in row if "." in k and not k.startswith(results)]
    parts += [f"{k} = {row[k]:g}" if isinstance(row[k], float) else f"{k} = {row[k]}" for k in axes]
    return ", ".join(parts)


def exceedance(value: float, limit: dict) -> float:
    """How far a figure is from its limit, as a ratio (> 1: failed); inf for a figure never reached.

    Parameters
    ----------
    value : float
        The figure, in its limit's unit.
    limit : dict
        ``{"limit", "comparison"}``: the bound and ``"<="`` or ``">="``.
    """
    if not math.isfinite(value):
        return math.inf
    if limit["comparison"] == "<=":
        return value / limit["limit"] if limit["limit"] else value
    return limit["limit"] / value if value else math.inf


def _failure_kind(message: str) -> str:
    """A failure message with its numbers blanked: the failures grouped by cause."""
    first = message.split(" | ")[1] if " | " in message else message
    first = first.split(" || ")[0]
    return re.sub(r"-?\d+(\.\d+)?(e-?\d+)?", "#", first).strip()


def summarize(run) -> dict:
    """Counts, pass rates and the worst case of every requirement figure of a `CampaignRun`."""
    rows = list(run.rows.values())
    ok = [r for r in rows if r.get("status") == "ok"]
    failed = [r for r in rows if r.get("status") != "ok"]
    kinds: dict[str, int] = {}
    for r in failed:
        kind = _failure_kind(str(r.get("error", "")))
        kinds[kind] = kinds.get(kind, 0) + 1
    figures = {}
    for column, limit in sorted(run.limits.items()):
        measured = [r for r in rows if r.get(column) is not None]
        if not measured:
            continue
        worst = max(measured, key=lambda r: exceedance(r[column], limit))
        figures[column] = {
            "requirement": limit["name"],
            "limit": f"{limit['comparison']} {limit['limit']:g} {limit['unit']}",
            "cases": len(measured),
            "passed": sum(int(r.get(f"{column}.passed", 0)) for r in measured),
            "worst": worst[column] if math.isfinite(worst[column]) else None,  # None: never (settled)
            "worst_case": worst["case_id"],
            "worst_at": where(worst),
        }
    summary = {
        "campaign": run.name,
        "cases": len(run.cases),
        "recorded": len(rows),
        "completed": len(ok),
        "failed": len(failed),
        "not_trimmed": sum(1 for r in rows if r.get("trimmed") == 0),  # the plant's output, not its log
        "failures": dict(sorted(kinds.items(), key=lambda kv: -kv[1])),
        "passed_every_requirement": sum(int(r.get("passed", 0)) for r in rows),
        "figures": figures,
        "case_wall_time_mean": float(np.mean([r["wall_time"] for r in rows if "wall_time" in r])) if rows else None,
    }
    paper = [f"{s}.{f}" for s, f in PAPER_REQUIREMENTS]
    if all(c in run.limits for c in paper):
        met = [r for r in ok if all(r.get(f"{c}.passed") == 1 for c in paper)]
        worst = max(ok, key=lambda r: max(exceedance(r.get(c, math.inf), run.limits[c]) for c in paper), default=None)
        summary["paper_requirements"] = {
            "requirements": [f"{run.limits[c]['name']} ({c.split('.')[0]}) {figures[c]['limit']}" for c in paper],
            "met_both": len(met),
            "of": len(rows),
            "worst_case": worst["case_id"] if worst else None,
            "worst_at": where(worst) if worst else None,
            "worst_values": {c: worst[c] for c in paper} if worst else None,
        }
    return summary


def summary_lines(summary: dict) -> list[str]:
    """The summary as the command prints it, one line per item."""
    lines = [
        f"{summary['recorded']} of {summary['cases']} cases recorded: {summary['completed']} completed, "
        f"{summary['failed']} failed; {summary['passed_every_requirement']} met every requirement"
    ]
    if summary.get("not_trimmed"):
        lines.append(f"  {summary['not_trimmed']} do not trim (the plant's output trimmed is false)")
    for kind, n in summary["failures"].items():
        lines.append(f"  failed {n:4d} x {kind}")
    paper = summary.get("paper_requirements")
    if paper:
        lines.append(
            f"paper's requirements met in both steps: {paper['met_both']} of {paper['of']} cases "
            f"({summary['completed']} flown)"
        )
        if paper["worst_case"]:
            values = ", ".join(f"{k} = {v:.4g}" for k, v in paper["worst_values"].items())
            lines.append(f"  worst case {paper['worst_case']} at {paper['worst_at']}: {values}")
    for column, f in summary["figures"].items():
        lines.append(
            f"{column}: {f['passed']} of {f['cases']} pass ({f['limit']}); "
            f"worst {'never' if f['worst'] is None else format(f['worst'], '.4g')} at {f['worst_at']}"
        )
    return lines
