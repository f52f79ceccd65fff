"""The campaign file (TOML): its keys, the grammar of an axis's values, and the checks that refuse a
file that cannot be run. The format is described in the README (Envelope-wide campaigns)."""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..scenarios import SCENARIOS

TRIM_AXES = ("mass", "altitude", "airspeed", "mach")  # in the order they are resolved
SPEED_AXES = ("airspeed", "mach")
SPEED_BOUNDS = ("v_min", "v_mo")
DEFAULT_LOWEST_ALTITUDE = 100.0  # [m] the scenarios' "sea level"
DEFAULT_STEP = 0.02  # [s]
_TOP_KEYS = {
    "name",
    "description",
    "kind",
    "scenarios",
    "stop_time",
    "step",
    "lowest_altitude",
    "grid",
    "random",
    "set",
    "engine",
}
# any values for "v_min", "v_mo" and the speed of sound: whether an axis's values parse does not
# depend on them
_PROBE_BOUNDS = {"v_min": 1.0, "v_mo": 2.0, "sound_speed": 1.0}


class CampaignError(Exception):
    """A campaign file or option that cannot be run; the message says why."""


@dataclass
class Campaign:
    """A campaign as its file defines it: the scenarios, the axes and the run settings.

    Parameters
    ----------
    name : str
        Names the default output folder, ``results/campaign-<name>``.
    scenarios : tuple of str
        The scenarios run at every case (names of ``tecs_cosim.scenarios.SCENARIOS``).
    grid : dict
        Axis name -> value spec; every combination of the axes' values is a case.
    random : dict
        Axis name -> distribution spec, drawn `samples` times per grid point.
    samples : int
        Random draws per grid point (0: no random axis).
    seed : int
        Seed of the random draws.
    fixed : dict
        ``"component.variable"`` -> value set in every case (the file's ``[set]``).
    stop_time : float or None
        Length of every run [s]; None: each scenario's own.
    step : float
        Communication step [s].
    lowest_altitude : float
        Altitudes below it are flown at it [m].
    description : str
        Free text.
    source : dict
        The file's content, as read.
    """

    name: str
    scenarios: tuple[str, ...]
    grid: dict = field(default_factory=dict)
    random: dict = field(default_factory=dict)
    samples: int = 0
    seed: int = 0
    fixed: dict = field(default_factory=dict)
    stop_time: float | None = None
    step: float = DEFAULT_STEP
    lowest_altitude: float = DEFAULT_LOWEST_ALTITUDE
    description: str = ""
    source: dict = field(default_factory=dict)
    kind = "envelope"  # the other kind, "hostile", is campaign.hostile's

    @classmethod
    def load(cls, path: Path) -> Campaign:
        """Read and check a campaign file; its name defaults to the file's stem.

        Raises CampaignError naming the file for a file that cannot be read or parsed.
        """
        path = Path(path)
        return cls.from_dict(read(path), default_name=path.stem)

    @classmethod
    def from_dict(cls, data: dict, default_name: str = "campaign") -> Campaign:
        """A campaign from a file's content (a TOML document as a dict), checked.

        Raises CampaignError for an unknown key, scenario or axis, and for values that do not parse.
        """
        unknown = set(data) - _TOP_KEYS
        if unknown:
            raise CampaignError(f"unknown keys {sorted(unknown)}; a campaign has {sorted(_TOP_KEYS)}")
        if data.get("kind", "envelope") != "envelope":
            raise CampaignError(f"kind {data['kind']!r}: this reads envelope campaigns (kinds: envelope, hostile)")
        scenarios = data.get("scenarios")
        if isinstance(scenarios, str):
            scenarios = [scenarios]
        if not scenarios or not all(isinstance(s, str) for s in scenarios):
            raise CampaignError("`scenarios` must list at least one scenario name")
        for s in scenarios:
            if s not in SCENARIOS:
                raise CampaignError(f"scenario {s!r} is not one of {', '.join(SCENARIOS)}")
        random = dict(data.get("random", {}))
        samples, seed = random.pop("samples", 0), random.pop("seed", 0)
        if random and not (isinstance(samples, int) and samples > 0):
            raise CampaignError("[random] needs `samples`, a positive integer")
        campaign = cls(
            name=str(data.get("name", default_name)),
            description=str(data.get("description", "")),
            scenarios=tuple(scenarios),
            grid=dict(data.get("grid", {})),
            random=random,
            samples=int(samples),
            seed=int(seed),
            fixed=dict(data.get("set", {})),
            stop_time=_positive(data, "stop_time", None),
            step=_positive(data, "step", DEFAULT_STEP),
            lowest_altitude=float(data.get("lowest_altitude", DEFAULT_LOWEST_ALTITUDE)),
            source=data,
        )
        campaign._check()
        return campaign

    def _check(self) -> None:
        axes = [*self.grid, *self.random]
        for name in axes:
            if name not in TRIM_AXES and "." not in name:
                raise CampaignError(f"axis {name!r}: an axis is {', '.join(TRIM_AXES)} or component.variable")
        for name in self.fixed:
            if "." not in name:
                raise CampaignError(f"[set] {name!r}: name a component.variable")
        if len(axes) != len(set(axes)):
            raise CampaignError("an axis is given both in [grid] and in [random]")
        if {"airspeed", "mach"} <= set(axes):
            raise CampaignError("give either airspeed or mach, not both")
        moved = [a for a in axes if a in TRIM_AXES]
        for s in self.scenarios:
            if moved and SCENARIOS[s].parameters.get("aircraft.initial_flight_path_angle", 0.0) != 0.0:
                raise CampaignError(f"{s} does not start level: it cannot be moved to other trim points ({moved})")
        foreign = [s for s in self.scenarios if SCENARIOS[s].plant != "Aircraft3DoF"]
        specs = {**self.grid, **self.random}
        bounded = [a for a in axes if a in SPEED_AXES and ("v_min" in repr(specs[a]) or "v_mo" in repr(specs[a]))]
        if foreign and bounded:
            plant = SCENARIOS[foreign[0]].plant
            raise CampaignError(f"{foreign[0]} flies {plant}: v_min and v_mo are the Citation's; give its airspeeds")
        for name, spec in self.grid.items():
            axis_values(name, spec, _PROBE_BOUNDS)
        for name, spec in self.random.items():
            draw(name, spec, np.random.default_rng(0), _PROBE_BOUNDS)

    def stop_time_of(self, scenario: str) -> float:
        """The length of the scenario's runs [s]: the campaign's `stop_time`, or the scenario's own."""
        return self.stop_time if self.stop_time is not None else SCENARIOS[scenario].stop_time

    def reference_trim(self) -> dict:
        """The altitude [m] and mass [kg] of the first scenario's trim: what a left-out trim axis
        means for the speed bounds."""
        p = SCENARIOS[self.scenarios[0]].parameters
        return {"altitude": p["aircraft.initial_altitude"], "mass": p["aircraft.initial_mass"]}

    def flown_altitude(self, altitude: float) -> float:
        """The altitude a case is flown at [m]: `altitude` [m], raised to `lowest_altitude`."""
        return max(float(altitude), self.lowest_altitude)


def read(path: Path) -> dict:
    """The content of a campaign file (TOML) of any kind.

    Raises CampaignError naming the file for a file that cannot be read or parsed.
    """
    try:
        text = Path(path).read_text()
    except OSError as error:
        raise CampaignError(f"{path}: {error.strerror or error}") from error
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise CampaignError(f"{path}: {error}") from error


def _positive(data: dict, key: str, default):
    if key not in data:
        return default
    value = data[key]
    if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0:
        raise CampaignError(f"`{key}` must be a positive number of seconds, not {value!r}")
    return float(value)


def _bound(name: str, value, bounds: dict) -> float:
    """A number, or "v_min" / "v_mo" for a speed axis (as a Mach number for `mach`)."""
    if isinstance(value, str):
        if name not in SPEED_AXES or value not in SPEED_BOUNDS:
            raise CampaignError(f"{name}: {value!r} is not a number" + (" (nor v_min, v_mo)" if name != "mass" else ""))
        speed = bounds[value]
        return speed / bounds["sound_speed"] if name == "mach" else speed
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise CampaignError(f"{name}: {value!r} is not a number")
    return float(value)


def _scalar(name: str, value, bounds: dict):
    return value if isinstance(value, bool) else _bound(name, value, bounds)


def axis_values(name: str, spec, bounds: dict) -> list:
    """The values of a grid axis.

    Parameters
    ----------
    name : str
        The axis.
    spec
        A number (or boolean), a list of them, ``{from, to, step}`` or ``{from, to, count}``.
    bounds : dict
        ``"v_min"``, ``"v_mo"`` [m/s] and ``"sound_speed"`` [m/s] at the case's altitude and mass:
        the values of the speed bounds a speed axis may name.
    """
    if isinstance(spec, list):
        if not spec:
            raise CampaignError(f"{name}: an empty list")
        return [_scalar(name, v, bounds) for v in spec]
    if isinstance(spec, dict):
        keys = set(spec)
        if keys == {"from", "to", "step"}:
            start, stop, step = (_bound(name, spec[k], bounds) for k in ("from", "to", "step"))
            if not step > 0:
                raise CampaignError(f"{name}: step {step} must be positive")
            n = math.floor((stop - start) / step + 1e-9)
            return [start + k * step for k in range(n + 1)] if n >= 0 else []
        if keys == {"from", "to", "count"}:
            start, stop = _bound(name, spec["from"], bounds), _bound(name, spec["to"], bounds)
            count = spec["count"]
            if not isinstance(count, int) or count < 1:
                raise CampaignError(f"{name}: count must be a positive integer")
            return [float(v) for v in np.linspace(start, stop, count)]
        raise CampaignError(f"{name}: a range is {{from, to, step}} or {{from, to, count}}, not {sorted(keys)}")
    return [_scalar(name, spec, bounds)]


def draw(name: str, spec, rng: np.random.Generator, bounds: dict):
    """One random value of an axis: ``{uniform = [low, high]}`` or ``{choice = [...]}``.

    `bounds` as for `axis_values`; `rng` advances by one draw.
    """
    if isinstance(spec, dict) and set(spec) == {"uniform"} and len(spec["uniform"]) == 2:
        low, high = (_bound(name, v, bounds) for v in spec["uniform"])
        return float(rng.uniform(low, high))
    if isinstance(spec, dict) and set(spec) == {"choice"} and spec["choice"]:
        options = [_scalar(name, v, bounds) for v in spec["choice"]]
        return options[int(rng.integers(len(options)))]
    raise CampaignError(f"{name}: a random axis is {{uniform = [low, high]}} or {{choice = [...]}}, not {spec!r}")
