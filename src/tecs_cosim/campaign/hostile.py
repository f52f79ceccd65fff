"""The campaign kind `hostile`: hostile-setpoint flights (`tecs_cosim.hostile_flights`), flight i of
the campaign's seed always the same flight, each flown along every combination of the file's
parameter axes and judged by the rules of `tecs_cosim.flight_properties`; its file (the README's
"Hostile setpoints" shows one), its cases, the task a worker flies and the regression case files of
the failures.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import os
import socket
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from ..flight_properties import RULES, FlightCase, checks
from ..hostile_flights import seeded_case
from .flight import ONE_CASE_PER_PROCESS, fly, one_line
from .spec import DEFAULT_STEP, CampaignError, axis_values

KIND = "hostile"
PACKAGE = "airspeed-step"  # the package flown: every trim value and setpoint is set by the case
REGRESSIONS = "regressions"  # <out>/regressions/: a case file per failing case
_TOP_KEYS = {"name", "description", "kind", "flights", "seed", "step", "grid", "set", "engine"}
_NO_BOUNDS = {"v_min": 0.0, "v_mo": 0.0, "sound_speed": 1.0}  # a parameter axis names no speed bound


@dataclass
class HostileCampaign:
    """A campaign of hostile-setpoint flights as its file defines it.

    Parameters
    ----------
    name : str
        Names the default output folder, ``results/campaign-<name>``.
    flights : int
        Flights 0 to ``flights - 1`` of the seed are flown.
    seed : int
        The seed of the flights (`hostile_flights.seeded_case`).
    grid : dict
        ``"component.variable"`` -> values (an axis as in an envelope campaign); every flight is
        flown at every combination.
    fixed : dict
        ``"component.variable"`` -> value set in every flight (the file's ``[set]``).
    step : float
        Communication step [s].
    description : str
        Free text.
    source : dict
        The file's content, as read.
    """

    name: str
    flights: int
    seed: int = 0
    grid: dict = field(default_factory=dict)
    fixed: dict = field(default_factory=dict)
    step: float = DEFAULT_STEP
    description: str = ""
    source: dict = field(default_factory=dict)
    kind = KIND
    scenarios = (PACKAGE,)  # the package the flights are flown on (checked like a scenario's)
    random: dict = field(default_factory=dict, init=False)  # no random axes: the flights are

    @classmethod
    def from_dict(cls, data: dict, default_name: str = "hostile") -> HostileCampaign:
        """A hostile campaign from a file's content (a TOML document as a dict), checked.

        Raises CampaignError for an unknown key, a missing or bad `flights`, `seed` or `step`, and
        an axis or [set] entry that does not name a component.variable or does not parse.
        """
        unknown = set(data) - _TOP_KEYS
        if unknown:
            raise CampaignError(f"unknown keys {sorted(unknown)}; a {KIND} campaign has {sorted(_TOP_KEYS)}")
        flights, seed, step = data.get("flights"), data.get("seed", 0), data.get("step", DEFAULT_STEP)
        if isinstance(flights, bool) or not isinstance(flights, int) or flights < 1:
            raise CampaignError(f"`flights` must be a positive integer, not {flights!r}")
        if isinstance(seed, bool) or not isinstance(seed, int):
            raise CampaignError(f"`seed` must be an integer, not {seed!r}")
        if isinstance(step, bool) or not isinstance(step, int | float) or not step > 0:
            raise CampaignError(f"`step` must be a positive number of seconds, not {step!r}")
        campaign = cls(
            name=str(data.get("name", default_name)),
            flights=flights,
            seed=seed,
            grid=dict(data.get("grid", {})),
            fixed=dict(data.get("set", {})),
            step=float(step),
            description=str(data.get("description", "")),
            source=data,
        )
        for name in [*campaign.grid, *campaign.fixed]:
            if "." not in name:
                raise CampaignError(f"{name!r}: a {KIND} campaign's axis or [set] entry names a component.variable")
        for name, spec in campaign.grid.items():
            axis_values(name, spec, _NO_BOUNDS)
        return campaign


@dataclass(frozen=True)
class HostileCase:
    """One flight of a hostile campaign at one combination of its axes.

    Parameters
    ----------
    index : int
        Its position in the campaign's order.
    seed : int
        The campaign's seed.
    flight : int
        The flight's number in the seed.
    values : dict
        The parameter axes' values at this case (``"component.variable"`` -> value).
    case : FlightCase
        The flight, with the axes' values and the file's [set] in its `parameters`.
    id : str
        Its identity: a digest of the flight and the run settings.
    """

    index: int
    seed: int
    flight: int
    values: dict
    case: FlightCase
    id: str


def expand(campaign: HostileCampaign) -> list[HostileCase]:
    """Every case, in a fixed order: the axes' combinations outermost, then the flights."""
    axes = {name: axis_values(name, spec, _NO_BOUNDS) for name, spec in campaign.grid.items()}
    flights = [seeded_case(campaign.seed, i) for i in range(campaign.flights)]
    out: list[HostileCase] = []
    for combination in itertools.product(*axes.values()):
        values = dict(zip(axes, combination))
        for i, flight in enumerate(flights):
            case = flown_case(campaign, flight, values)
            identity = {"kind": KIND, "seed": campaign.seed, "flight": i, "case": asdict(case), "step": campaign.step}
            digest = hashlib.sha1(json.dumps(identity, sort_keys=True, default=repr).encode()).hexdigest()
            out.append(HostileCase(len(out), campaign.seed, i, values, case, digest[:12]))
    return out


def flown_case(campaign: HostileCampaign, flight: FlightCase, values: dict | None = None) -> FlightCase:
    """The seed's `flight` as the campaign flies it: the file's [set] and the axes' `values` as its
    parameters."""
    return FlightCase(**{**flight.__dict__, "parameters": campaign.fixed | (values or {})})


def tasks(campaign: HostileCampaign, packages: dict[str, Path], cases: list[HostileCase]) -> list[dict]:
    """The task of each case, as `run_flight` takes it (`packages`: PACKAGE -> its .ssp, an
    absolute path)."""
    return [{"ssp": str(packages[PACKAGE]), "case": c.case.to_json(), "step": campaign.step} for c in cases]


def case_columns(case: HostileCase) -> dict:
    """The table columns that say which case a row is: index, id, seed's flight number, kind,
    start point (altitude [m], true airspeed [m/s], mass [kg], fuel burn), length [s], axes."""
    c = case.case
    return {
        "case": case.index,
        "case_id": case.id,
        "seed": case.seed,
        "flight": case.flight,
        "kind": c.label,
        "altitude": c.altitude,
        "airspeed": c.airspeed,
        "mass": c.mass,
        "fuel_burn": int(c.fuel_burn),
        "stop_time": c.stop_time,
    } | case.values


def column_rank(column: str) -> tuple:
    """The header's order, as a sort key: the case, its axes, its outcome, the rules' figures (in
    the order of RULES, each with its pass), the wall time, the messages."""
    head = ["case", "case_id", "seed", "flight", "kind", "altitude", "airspeed", "mass", "fuel_burn", "stop_time"]
    middle = ["status", "passed", "reach_checked"]
    tail = ["wall_time", "worker", "violations", "error"]
    rule = column.removesuffix(".passed")
    if column in head:
        return (0, head.index(column))
    if column in middle:
        return (2, middle.index(column))
    if rule in RULES:
        return (3, list(RULES).index(rule), column.endswith(".passed"))
    if column in tail:
        return (4, tail.index(column))
    return (1,)  # a parameter axis


def rule_limits() -> dict:
    """Rule column -> its name, limit, comparison and unit (as a figure's limit in campaign.json)."""
    return {
        rule: {"name": rule, "limit": limit, "comparison": c, "unit": unit} for rule, (limit, c, unit) in RULES.items()
    }


def run_flight(task: dict, reuse: bool = True) -> dict:
    """Fly one case and judge it; never raises for the case's own failure. One case runs at a time
    in a process.

    Parameters
    ----------
    task : dict
        ``{"ssp", "case" (FlightCase JSON), "step"}`` (see `tasks`), and optionally ``"engine"``
        (`flight.fly`'s; "fmi" if not given).
    reuse : bool
        Keep the package's FMUs in the process for the next case (`flight.fly`).

    Returns
    -------
    dict
        ``{"row": the result columns, "limits": rule_limits()}``: `status` ``ok`` with each rule's
        figure and pass and the broken rules' messages in `violations`, or ``failed`` with the
        message in `error` (the flight could not be flown: no package, no trim).
    """
    with ONE_CASE_PER_PROCESS:
        started = time.perf_counter()
        case = FlightCase.from_json(task["case"])
        row: dict = {}
        try:
            if not Path(task["ssp"]).is_file():
                raise FileNotFoundError(f"{task['ssp']} not found on {socket.gethostname()}")
            result = fly(task["ssp"], case.overrides(), case.stop_time, task["step"], reuse, task.get("engine", "fmi"))
            found = checks(case, result)
            row = {"status": "ok", "passed": int(all(c.passed for c in found))}
            row["reach_checked"] = int(any(c.rule == "final_altitude_error" for c in found))
            for c in found:
                row[c.rule] = c.value
                row[f"{c.rule}.passed"] = int(c.passed)
            row["violations"] = " | ".join(dict.fromkeys(c.message for c in found if not c.passed))
        except Exception as error:  # a case's failure is a result, never a stop
            row = {"status": "failed", "passed": 0, "error": one_line(error) or type(error).__name__}
        row["wall_time"] = time.perf_counter() - started
        row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
        return {"row": row, "limits": rule_limits()}


def regression_cases(cases: list[HostileCase], rows: dict[str, dict]) -> dict[str, FlightCase]:
    """File name -> case file content of every recorded case that did not pass (the form
    `tests/property/regressions/` reads), labelled with its flight and what it broke."""
    out = {}
    for c in cases:
        row = rows.get(c.id)
        if row is None or row.get("passed") == 1:
            continue
        broke = row.get("violations") or row.get("error") or "failed"
        label = f"{c.case.label}, hostile flight {c.flight} of seed {c.seed}: {broke}"
        out[f"{c.case.label.replace(' ', '-')}-flight-{c.flight}-{c.id}.json"] = FlightCase(
            **{**c.case.__dict__, "label": label}
        )
    return out


def write_regressions(cases: list[HostileCase], rows: dict[str, dict], out: Path) -> list[Path]:
    """Write `regression_cases` into ``<out>/regressions/``; returns the files written."""
    found = regression_cases(cases, rows)
    if not found:
        return []
    folder = Path(out) / REGRESSIONS
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, case in found.items():
        path = folder / name
        path.write_text(case.to_json() + "\n")
        paths.append(path)
    return paths
