"""Plans for the native C co-simulation master of `benchmarks/c_host/fmi2_cosim.c`.

The master is a test and benchmark host: it knows FMI, not SSP. A plan names the unzipped FMUs of
a scenario's package, the scenario's parameters, the package's connections by value reference and
the Real outputs to print, one item a line (the format is in the C file's header).
"""

from __future__ import annotations

import zipfile
from pathlib import Path

from fmpy import read_model_description

from .scenarios import SCENARIOS
from .ssp import COMPONENTS, connections


def write_plan(ssp: Path, scenario: str, folder: Path, copies: int = 1) -> Path:
    """Unzip the package `ssp` into `folder` and write the plan `folder/plan.txt`.

    Parameters
    ----------
    ssp : Path
        The scenario's SSP package (its FMUs are in `resources/`).
    scenario : str
        The scenario whose parameters the plan sets.
    folder : Path
        Where the FMUs are unzipped and the plan written.
    copies : int
        How many independent co-simulations of the package the plan holds (each its own instances,
        all in one process); their outputs must then be equal.

    Returns
    -------
    Path
        The plan file.
    """
    folder = Path(folder).resolve()
    with zipfile.ZipFile(ssp) as archive:
        archive.extractall(folder / "package")
    references, lines, index = {}, [], {}
    for component, model in COMPONENTS:
        fmu = folder / "package" / "resources" / f"{model}.fmu"
        unzipped = folder / component
        with zipfile.ZipFile(fmu) as archive:
            archive.extractall(unzipped)
        description = read_model_description(str(fmu))
        references[component] = {v.name: (v.valueReference, v.type, v.causality) for v in description.modelVariables}
        index[component] = (unzipped, description.coSimulation.modelIdentifier, description.guid)
    parameters = SCENARIOS[scenario].parameters
    for copy in range(copies):
        base = copy * len(COMPONENTS)
        number = {component: base + k for k, (component, _) in enumerate(COMPONENTS)}
        for component, _ in COMPONENTS:
            unzipped, identifier, guid = index[component]
            lines.append(f"fmu {unzipped} {identifier} {guid}")
        for name, value in parameters.items():
            component, variable = name.split(".", 1)
            vr, kind, _ = references[component][variable]
            word = {"Real": "real", "Boolean": "bool"}[kind]
            lines.append(f"{word} {number[component]} {vr} {float(value)!r}")
        for start, output, end, input_ in connections():
            source, target = references[start][output][0], references[end][input_][0]
            lines.append(f"connect {number[start]} {source} {number[end]} {target}")
        for component, _ in COMPONENTS:
            for vr, kind, causality in references[component].values():
                if kind == "Real" and causality == "output":
                    lines.append(f"output {number[component]} {vr}")
    plan = folder / "plan.txt"
    plan.write_text("\n".join(lines) + "\n")
    return plan


def read_outputs(text: str) -> dict[tuple[int, int], float]:
    """The master's printed outputs, by (instance, value reference)."""
    found = {}
    for line in text.splitlines():
        if line.startswith("output "):
            _, instance, vr, value = line.split()
            found[(int(instance), int(vr))] = float(value)
    return found
