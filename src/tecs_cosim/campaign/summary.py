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
        ``{"limit", "comparison"}``: the bound and ``"<="`` (or ``"<"``) or ``">="``.
    """
    if not math.isfinite(value):
        return math.inf
    if limit["comparison"] in ("<=", "<"):
        return value / limit["limit"] if limit["limit"] else value
    return limit["limit"] / value if value else math.inf


def _failure_kind(message: str) -> str:
    """A failure message with its numbers blanked: the failures grouped by cause."""
    first = message.split(" | ")[1] if " | " in message else message
    first = first.split(" || ")[0]
    return re.sub(r"-?\d+(\.\d+)?(e-?\d+)?", "#", first).strip()


def figure_summary(rows: list[dict], limits, at=where) -> dict:
    """Per figure column: its limit, how many rows have it and pass it, the worst value and its case.

    Parameters
    ----------
    rows : list of dict
        The table's rows.
    limits : iterable
        (column, ``{"name", "limit", "comparison", "unit"}``) pairs, in the order wanted.
    at : callable
        Row -> the case in words.
    """
    figures = {}
    for column, limit in limits:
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
            "worst_at": at(worst),
        }
    return figures


def flight_where(row: dict) -> str:
    """A hostile flight in words: its number, kind, start point and parameter axes."""
    axes = [k for k in row if "." in k and not k.endswith(".passed")]
    parts = [f"flight {row.get('flight')} of seed {row.get('seed')} ({row.get('kind', '')})"]
    if "altitude" in row:
        parts.append(f"from {row['altitude']:.0f} m, {row['airspeed']:.1f} m/s, {row['mass']:.0f} kg")
    parts += [f"{k} = {row[k]}" for k in axes]
    return ", ".join(parts)


def summarize_hostile(run) -> dict:
    """The tally of a hostile campaign's `CampaignRun`: flights flown and passed (per kind and per
    parameter combination), the broken rules, and per rule how many flights it judged, how many
    kept it and the worst figure with its flight."""
    rows = list(run.rows.values())
    ok = [r for r in rows if r.get("status") == "ok"]
    kinds: dict[str, dict] = {}
    for r in ok:
        tally = kinds.setdefault(str(r.get("kind")), {"flown": 0, "passed": 0, "reach_checked": 0})
        tally["flown"] += 1
        tally["passed"] += int(r.get("passed", 0))
        tally["reach_checked"] += int(r.get("reach_checked", 0))
    broken: dict[str, int] = {}
    for column in run.limits:
        n = sum(1 for r in ok if r.get(f"{column}.passed") == 0)
        if n:
            broken[column] = n
    return {
        "campaign": run.name,
        "cases": len(run.cases),
        "recorded": len(rows),
        "flown": len(ok),
        "failed_to_fly": len(rows) - len(ok),
        "failures": {r["case_id"]: r.get("error", "") for r in rows if r.get("status") != "ok"},
        "passed": sum(int(r.get("passed", 0)) for r in ok),
        "kinds": kinds,
        "broken_rules": broken,
        "rules": figure_summary(rows, run.limits.items(), flight_where),
        "flight_wall_time_mean": float(np.mean([r["wall_time"] for r in rows if "wall_time" in r])) if rows else None,
    }


def hostile_lines(summary: dict) -> list[str]:
    """A hostile campaign's summary as the command prints it."""
    lines = [
        f"{summary['recorded']} of {summary['cases']} flights recorded: {summary['flown']} flown, "
        f"{summary['passed']} kept every rule, {summary['failed_to_fly']} could not be flown"
    ]
    for kind, t in summary["kinds"].items():
        lines.append(f"  {kind}: {t['flown']} flown, {t['passed']} passed, {t['reach_checked']} reach checked")
    for case_id, message in summary["failures"].items():
        lines.append(f"  not flown {case_id}: {message}")
    for rule, n in summary["broken_rules"].items():
        lines.append(f"  broken {n:4d} x {rule}")
    for rule, f in summary["rules"].items():
        worst = "none" if f["worst"] is None else format(f["worst"], ".6g")
        lines.append(f"{rule}: {f['passed']} of {f['cases']} keep it ({f['limit']}); worst {worst} at {f['worst_at']}")
    return lines


def summarize(run) -> dict:
    """Counts, pass rates and the worst case of every requirement figure of a `CampaignRun`."""
    rows = list(run.rows.values())
    ok = [r for r in rows if r.get("status") == "ok"]
    failed = [r for r in rows if r.get("status") != "ok"]
    kinds: dict[str, int] = {}
    for r in failed:
        kind = _failure_kind(str(r.get("error", "")))
        kinds[kind] = kinds.get(kind, 0) + 1
    figures = figure_summary(rows, sorted(run.limits.items()))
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
