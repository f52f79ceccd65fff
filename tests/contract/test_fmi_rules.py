"""Each built modelDescription.xml against the rules of FMI 2.0, and the FMUs against what it says.

The rules are read from the standard (FMI 2.0.x, section 2.2.7, the tables of causality,
variability and initial and the start-value rules; section 2.2.8 and the schema's documentation of
ModelStructure), not from the project's code: the XML is parsed here with ElementTree and checked
by `fmi2_problems` alone, without the contract or the build. `fmpy validate` must be clean as well.
Then measured: no output changes when an input is set and no step is taken (what `Outputs
dependencies=""` promises), and in initialization mode no initial unknown changes when a known it
does not list changes (what `InitialUnknowns dependencies` promise).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
import zipfile
from collections import Counter
from dataclasses import dataclass, field

import pytest
from fmi_instance import Instance
from fmpy.validation import validate_fmu

from tecs_cosim.contract import FMUS

CAUSALITIES = ("parameter", "calculatedParameter", "input", "output", "local", "independent")
VARIABILITIES = ("constant", "fixed", "tunable", "discrete", "continuous")
# FMI 2.0 table of causality x variability: the allowed combinations and the case of `initial`
# (A: exact only; B: approx or calculated, default calculated; C: exact, approx or calculated,
# default calculated; D and E: initial not allowed)
CASES = {
    ("output", "constant"): "A",
    ("local", "constant"): "A",
    ("parameter", "fixed"): "A",
    ("parameter", "tunable"): "A",
    ("calculatedParameter", "fixed"): "B",
    ("calculatedParameter", "tunable"): "B",
    ("local", "fixed"): "B",
    ("local", "tunable"): "B",
    ("output", "discrete"): "C",
    ("output", "continuous"): "C",
    ("local", "discrete"): "C",
    ("local", "continuous"): "C",
    ("input", "discrete"): "D",
    ("input", "continuous"): "D",
    ("independent", "continuous"): "E",
}
INITIAL = {
    "A": ({"exact"}, "exact"),
    "B": ({"approx", "calculated"}, "calculated"),
    "C": ({"exact", "approx", "calculated"}, "calculated"),
    "D": (set(), None),
    "E": (set(), None),
}
TYPES = ("Real", "Integer", "Boolean", "String", "Enumeration")


@dataclass
class Checked:
    """The outcome of the rules on one modelDescription.xml: how often each rule was applied, and
    every violation found."""

    applied: Counter = field(default_factory=Counter)
    problems: list[str] = field(default_factory=list)

    def rule(self, name: str, ok: bool, why: str) -> None:
        self.applied[name] += 1
        if not ok:
            self.problems.append(f"{name}: {why}")


@dataclass
class Var:
    index: int
    name: str
    causality: str
    variability: str
    initial: str | None  # as written, None when absent
    type: str
    attributes: dict

    @property
    def effective_initial(self) -> str | None:
        case = CASES.get((self.causality, self.variability))
        return self.initial if self.initial is not None else (INITIAL[case][1] if case else None)


def parse(xml: bytes) -> tuple[ET.Element, list[Var]]:
    root = ET.fromstring(xml)
    out = []
    for index, sv in enumerate(root.find("ModelVariables"), start=1):
        typed = next(child for child in sv if child.tag in TYPES)
        out.append(
            Var(
                index,
                sv.get("name"),
                sv.get("causality", "local"),  # the standard's defaults
                sv.get("variability", "continuous"),
                sv.get("initial"),
                typed.tag,
                dict(typed.attrib),
            )
        )
    return root, out


def _number(text: str, kind: str) -> float:
    return float(text) if kind == "Real" else int(text)


def fmi2_problems(xml: bytes) -> Checked:
    """Check one modelDescription.xml against the FMI 2.0 rules named in the module docstring."""
    c = Checked()
    root, variables = parse(xml)
    c.rule("fmiVersion is 2.0", root.get("fmiVersion") == "2.0", root.get("fmiVersion"))
    names = Counter(v.name for v in variables)
    c.rule("variable names unique", all(n == 1 for n in names.values()), str([n for n, k in names.items() if k > 1]))
    units = {u.get("name") for u in root.iterfind("UnitDefinitions/Unit")}
    types = {t.get("name"): t for t in root.iterfind("TypeDefinitions/SimpleType")}
    by_index = {v.index: v for v in variables}
    for v in variables:
        where = f"{v.name} ({v.causality}, {v.variability}, initial {v.initial})"
        c.rule("causality is one of FMI 2.0's", v.causality in CAUSALITIES, where)
        c.rule("variability is one of FMI 2.0's", v.variability in VARIABILITIES, where)
        case = CASES.get((v.causality, v.variability))
        c.rule("causality x variability is allowed", case is not None, where)
        if case is None:
            continue
        allowed, _ = INITIAL[case]
        c.rule(
            f"initial allowed for case {case}",
            v.initial is None or v.initial in allowed,
            f"{where}: allowed {sorted(allowed) or 'none'}",
        )
        c.rule("only a Real is continuous", v.variability != "continuous" or v.type == "Real", where)
        has_start = "start" in v.attributes
        needs_start = v.effective_initial in ("exact", "approx") or v.causality == "input"
        forbids_start = v.effective_initial == "calculated" or v.causality == "independent"
        c.rule("start given where FMI 2.0 requires one", has_start or not needs_start, where)
        c.rule("no start where FMI 2.0 forbids one", not (has_start and forbids_start), where)
        if v.type in ("Real", "Integer"):
            declared = types.get(v.attributes.get("declaredType"))
            low = v.attributes.get("min", declared.find(v.type).get("min") if declared is not None else None)
            high = v.attributes.get("max", declared.find(v.type).get("max") if declared is not None else None)
            low = -math.inf if low is None else _number(low, v.type)
            high = math.inf if high is None else _number(high, v.type)
            c.rule("min <= max", low <= high, f"{where}: [{low}, {high}]")
            if has_start:
                start = _number(v.attributes["start"], v.type)
                c.rule("min <= start <= max", low <= start <= high, f"{where}: start {start} in [{low}, {high}]")
        if v.type == "Real":
            if "declaredType" in v.attributes:
                c.rule("declaredType is defined", v.attributes["declaredType"] in types, where)
            if "unit" in v.attributes:
                c.rule("unit is defined", v.attributes["unit"] in units, where)

    structure = root.find("ModelStructure")
    c.rule(
        "no Derivatives (none exposed: the InitialUnknowns rule below is complete)",
        structure.find("Derivatives") is None,
        "",
    )

    def check_list(list_name: str, expected: list[Var], knowns: set[int]) -> None:
        unknowns = structure.findall(f"{list_name}/Unknown")
        indices = [int(u.get("index")) for u in unknowns]
        c.rule(
            f"{list_name} lists exactly what FMI 2.0 requires",
            sorted(indices) == sorted(v.index for v in expected) and len(set(indices)) == len(indices),
            f"{list_name}: {sorted(indices)}, expected {sorted(v.index for v in expected)}",
        )
        c.rule(f"{list_name} ordered by index", indices == sorted(indices), str(indices))
        for u in unknowns:
            name = by_index.get(int(u.get("index")))
            name = name.name if name else u.get("index")
            c.rule(f"{list_name}: dependencies declared", u.get("dependencies") is not None, name)
            if u.get("dependencies") is None:
                continue
            deps = [int(d) for d in u.get("dependencies").split()]
            c.rule(f"{list_name}: dependency indices exist", all(d in by_index for d in deps), f"{name}: {deps}")
            c.rule(
                f"{list_name}: dependency indices ascending, no repeats", deps == sorted(set(deps)), f"{name}: {deps}"
            )
            c.rule(
                f"{list_name}: dependencies are knowns",
                all(d in knowns for d in deps),
                f"{name}: {[by_index[d].name for d in deps if d in by_index and d not in knowns]}",
            )
            kinds = u.get("dependenciesKind")
            if kinds is not None:
                c.rule(f"{list_name}: dependenciesKind matches dependencies", len(kinds.split()) == len(deps), name)

    outputs = [v for v in variables if v.causality == "output"]
    # knowns at a communication point: inputs, (exposed) states, the independent variable
    step_knowns = {v.index for v in variables if v.causality in ("input", "independent")}
    check_list("Outputs", outputs, step_knowns)
    initial_unknowns = [
        v
        for v in variables
        if (v.causality == "output" and v.effective_initial in ("approx", "calculated"))
        or v.causality == "calculatedParameter"
    ]
    # knowns in initialization mode: inputs, variables with initial = exact, the independent variable
    init_knowns = {
        v.index for v in variables if v.causality in ("input", "independent") or v.effective_initial == "exact"
    }
    if initial_unknowns or structure.find("InitialUnknowns") is not None:
        check_list("InitialUnknowns", initial_unknowns, init_knowns)
    return c


def model_description(fmu) -> bytes:
    with zipfile.ZipFile(fmu) as z:
        return z.read("modelDescription.xml")


@pytest.fixture(params=sorted(FMUS))
def model(request):
    return request.param


def test_model_description_keeps_the_fmi2_rules_and_fmpy_validate_is_clean(model, fmu_dir):
    fmu = fmu_dir / f"{model}.fmu"
    checked = fmi2_problems(model_description(fmu))
    assert checked.problems == []
    assert validate_fmu(str(fmu)) == []
    print(f"{model}: {len(checked.applied)} rules, {sum(checked.applied.values())} checks")


def test_rule_count(fmu_dir, record_property):
    """The count reported for issue 12: distinct rules, and checks over every FMU. The rules
    that carry the issue's findings must have been applied (a missing list would skip them)."""
    rules, checks = set(), 0
    for model in FMUS:
        checked = fmi2_problems(model_description(fmu_dir / f"{model}.fmu"))
        rules |= set(checked.applied)
        checks += sum(checked.applied.values())
    # a "summary line" is printed at the end of the run by tests/conftest.py (with or without xdist)
    record_property(
        "summary line",
        f"FMI 2.0 rules: {len(rules) + 1} distinct (with fmpy validate), {checks} checks on the {len(FMUS)} FMUs",
    )
    assert {
        "initial allowed for case C",
        "no start where FMI 2.0 forbids one",
        "min <= start <= max",
        "Outputs lists exactly what FMI 2.0 requires",
        "Outputs: dependencies are knowns",
        "InitialUnknowns lists exactly what FMI 2.0 requires",
        "InitialUnknowns: dependencies are knowns",
    } <= rules


def _edit(xml: bytes, edit) -> bytes:
    root = ET.fromstring(xml)
    edit(root)
    return ET.tostring(root)


def _variable(root, name):
    return next(sv for sv in root.find("ModelVariables") if sv.get("name") == name)


def _real(root, name):
    return _variable(root, name).find("Real")


# Violations planted in the plant's real modelDescription.xml: each must be found by its rule (others may
# fire too: a calculated output made exact also leaves InitialUnknowns).
PLANTED = {
    "start on a calculated output": (lambda r: _real(r, "altitude").set("start", "7000.0"), "no start where"),
    "an exact output without start": (lambda r: _variable(r, "altitude").set("initial", "exact"), "start given where"),
    "initial on an input": (lambda r: _variable(r, "elevator_command").set("initial", "exact"), "initial allowed"),
    "calculated parameter": (lambda r: _variable(r, "initial_mass").set("initial", "calculated"), "initial allowed"),
    "a continuous parameter": (lambda r: _variable(r, "initial_mass").set("variability", "continuous"), "causality x"),
    "a continuous Boolean": (lambda r: _variable(r, "trimmed").set("variability", "continuous"), "only a Real"),
    "start beyond max": (lambda r: _real(r, "initial_mass").set("max", "5000.0"), "min <= start <= max"),
    "min above max": (lambda r: _real(r, "initial_mass").set("min", "1e9"), "min <= max"),
    "an output missing": (
        lambda r: r.find("ModelStructure/Outputs").remove(r.find("ModelStructure/Outputs")[0]),
        "Outputs lists exactly",
    ),
    "an initial unknown missing": (
        lambda r: r.find("ModelStructure/InitialUnknowns").remove(r.find("ModelStructure/InitialUnknowns")[-1]),
        "InitialUnknowns lists exactly",
    ),
    "outputs out of order": (
        lambda r: r.find("ModelStructure/Outputs").insert(0, r.find("ModelStructure/Outputs")[-1]),
        "Outputs ordered",
    ),
    "a dependency on an output": (
        lambda r: r.find("ModelStructure/InitialUnknowns")[0].set("dependencies", "3 21"),
        "dependencies are knowns",
    ),
    "an output depending on a parameter": (
        lambda r: r.find("ModelStructure/Outputs")[0].set("dependencies", "3"),
        "dependencies are knowns",
    ),
    "a dependency that does not exist": (
        lambda r: r.find("ModelStructure/Outputs")[0].set("dependencies", "1 999"),
        "indices exist",
    ),
    "dependencies unordered": (
        lambda r: r.find("ModelStructure/InitialUnknowns")[0].set("dependencies", "4 3"),
        "ascending",
    ),
    "no dependencies": (lambda r: r.find("ModelStructure/Outputs")[0].attrib.pop("dependencies"), "declared"),
    "an undefined unit": (lambda r: _real(r, "altitude").set("unit", "ft"), "unit is defined"),
}


@pytest.mark.parametrize("planted", PLANTED)
def test_a_planted_violation_is_found(planted, plant_fmu):
    xml = model_description(plant_fmu)
    assert fmi2_problems(xml).problems == []
    edit, rule = PLANTED[planted]
    problems = fmi2_problems(_edit(xml, edit)).problems
    assert any(rule in p for p in problems), problems


# --- what the XML says, measured on the FMUs ------------------------------------------------------


def _structure(fmu) -> tuple[list[Var], dict[str, list[str]], dict[str, list[str]]]:
    """The variables, and per output (initial unknown) the names its dependencies list."""
    root, variables = parse(model_description(fmu))
    by_index = {v.index: v.name for v in variables}

    def listed(path):
        return {
            by_index[int(u.get("index"))]: [by_index[int(d)] for d in u.get("dependencies").split()]
            for u in root.iterfind(f"ModelStructure/{path}/Unknown")
        }

    return variables, listed("Outputs"), listed("InitialUnknowns")


def _read(inst: Instance, names: list[str]) -> list:
    get = {"Real": inst.slave.getReal, "Integer": inst.slave.getInteger, "Boolean": inst.slave.getBoolean}
    return [get[inst.type[n]]([inst.vr[n]])[0] for n in names]


def _start(v: Var) -> float | bool:
    return v.attributes["start"] == "true" if v.type == "Boolean" else float(v.attributes["start"])


def _nudged(v: Var, value: float | bool | None = None) -> float | bool:
    """A valid value of a known near `value` (default: its start), and different from it."""
    value = _start(v) if value is None else value
    if v.type == "Boolean":
        return not value
    high = float(v.attributes.get("max", math.inf))
    step = 1e-3 * max(abs(value), 1.0)
    return value + step if value + step <= high else value - step


def _same(a, b) -> bool:
    return a == b or (isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b))


@pytest.mark.parametrize("steps", [0, 3])
def test_no_output_changes_when_an_input_is_set_without_a_step(model, fmu_dir, steps):
    """Outputs dependencies="" promise no direct feedthrough: after initialization (and after a few
    steps) setting any input, or all of them, changes no output until the next step."""
    fmu = fmu_dir / f"{model}.fmu"
    variables, outputs, _ = _structure(fmu)
    inputs = [v for v in variables if v.causality == "input"]
    inst = Instance(fmu, "feedthrough").initialize()
    try:
        for _ in range(steps):
            assert inst.step() == 0
        names = list(outputs)
        before = _read(inst, names)
        assert all(not isinstance(x, float) or math.isfinite(x) for x in before)
        for v in inputs:
            inst.set(**{v.name: _nudged(v)})
            after = _read(inst, names)
            free = [n for n in names if v.name not in outputs[n]]
            assert [a for n, a in zip(names, after) if n in free] == [b for n, b in zip(names, before) if n in free], (
                v.name
            )
        assert inst.step() == 0
    finally:
        inst.close()


@pytest.mark.parametrize("switches", ["at their starts", "flipped"])
def test_initial_unknowns_depend_on_no_known_they_do_not_list(model, fmu_dir, switches):
    """In initialization mode, each known (parameter or input) nudged alone: every initial unknown
    that does not list it keeps its value; and what is read in initialization mode is what the FMU
    starts from. Once with the Boolean parameters at their starts, once flipped (climb mode, fuel burn)."""
    fmu = fmu_dir / f"{model}.fmu"
    variables, _, initial = _structure(fmu)
    knowns = [v for v in variables if v.causality in ("input", "parameter") and v.type in ("Real", "Boolean")]
    values = {v.name: _start(v) for v in knowns}
    if switches == "flipped":
        values |= {v.name: not values[v.name] for v in knowns if v.type == "Boolean"}
    names = list(initial)
    inst = Instance(fmu, "dependencies")
    try:
        inst.slave.setupExperiment(startTime=0.0)
        inst.slave.enterInitializationMode()
        inst.set(**values)
        base = _read(inst, names)
        moved = Counter()
        for v in knowns:
            inst.set(**{v.name: _nudged(v, values[v.name])})
            after = _read(inst, names)
            for n, a, b in zip(names, after, base):
                if not _same(a, b):
                    assert v.name in initial[n], f"{n} changed with {v.name}, which its dependencies do not list"
                    moved[v.name] += 1
            inst.set(**{v.name: values[v.name]})
            assert all(_same(a, b) for a, b in zip(_read(inst, names), base)), v.name
        assert all(not isinstance(b, float) or math.isfinite(b) for b in base)
        # what a master reads in initialization mode is what the FMU starts from: all inputs moved
        inst.set(**{v.name: _nudged(v, values[v.name]) for v in knowns if v.causality == "input"})
        during = _read(inst, names)
        inst.slave.exitInitializationMode()
        assert all(_same(a, b) for a, b in zip(_read(inst, names), during))
        # the test can fail: knowns do move initial unknowns (every FMU has some)
        assert moved
    finally:
        inst.close()


def test_ranges_are_the_contracts_valid_ranges(model, fmu_dir):
    """min/max are written exactly where the contract has a valid range, the range the FMU refuses
    values outside of (tests/contract/test_bad_input.py sets the nearest double beyond each)."""
    variables, _, _ = _structure(fmu_dir / f"{model}.fmu")
    written = {
        v.name: (float(v.attributes["min"]), float(v.attributes["max"]))
        for v in variables
        if "min" in v.attributes or "max" in v.attributes
    }
    assert written == {v.name: v.valid for v in FMUS[model] if v.valid is not None}
