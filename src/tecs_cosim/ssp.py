"""The SSP package: the system structure (SSD) generated from the interface contract, the
scenarios' parameter sets (SSV), and the .ssp archives.

The system has three components wired component to component only (no system-level connectors,
which libcosim and Ecos refuse): every input of a component is connected to the output of the
same name of another component. Components are listed in the stepping order: setpoints,
autopilot, aircraft.

`tecs-cosim write-ssp` writes `ssp/SystemStructure.ssd` and `ssp/<scenario>.ssv` (committed; a test
keeps them equal to what this module generates); `build_fmus.py` packs `dist/<scenario>.ssp`.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

from .contract import FMUS, UNITS
from .scenarios import SCENARIOS

ROOT = Path(__file__).resolve().parents[2]
SSP_DIR = ROOT / "ssp"
COMPONENTS = (("setpoints", "SetpointSchedule"), ("autopilot", "TecsController"), ("aircraft", "Aircraft3DoF"))
NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
}
for _prefix, _uri in NS.items():
    ET.register_namespace(_prefix, _uri)


def _q(prefix: str, tag: str) -> str:
    return f"{{{NS[prefix]}}}{tag}"


def connections() -> list[tuple[str, str, str, str]]:
    """(start component, output, end component, input) for every input of every component."""
    outputs = {}
    for component, model in COMPONENTS:
        for v in FMUS[model]:
            if v.causality == "output":
                outputs.setdefault(v.name, []).append(component)
    found = []
    for component, model in COMPONENTS:
        for v in FMUS[model]:
            if v.causality != "input":
                continue
            sources = [c for c in outputs.get(v.name, []) if c != component]
            if len(sources) != 1:
                raise ValueError(f"input {component}.{v.name} has {len(sources)} possible sources")
            found.append((sources[0], v.name, component, v.name))
    return found


def _units_element(parent_prefix: str, names: set[str]) -> ET.Element:
    units = ET.Element(_q(parent_prefix, "Units"))
    for name in sorted(names):
        unit = ET.SubElement(units, _q("ssc", "Unit"), name=name)
        ET.SubElement(unit, _q("ssc", "BaseUnit"), {k: str(e) for k, e in UNITS[name][1].items()})
    return units


def system_structure(scenario: str | None = None) -> ET.Element:
    """The SSD; with a scenario, its parameter set bound on the system."""
    root = ET.Element(_q("ssd", "SystemStructureDescription"), version="1.0", name="tecs-citation")
    system = ET.SubElement(
        root,
        _q("ssd", "System"),
        name="tecs",
        description="TECS autopilot flying the Citation II plant, setpoints from a schedule",
    )
    elements = ET.SubElement(system, _q("ssd", "Elements"))
    used_units: set[str] = set()
    for component, model in COMPONENTS:
        element = ET.SubElement(
            elements,
            _q("ssd", "Component"),
            name=component,
            type="application/x-fmu-sharedlibrary",
            source=f"resources/{model}.fmu",
        )
        connectors = ET.SubElement(element, _q("ssd", "Connectors"))
        for v in FMUS[model]:
            if v.causality not in ("input", "output"):
                continue
            connector = ET.SubElement(connectors, _q("ssd", "Connector"), name=v.name, kind=v.causality)
            if v.type == "Real":
                ET.SubElement(connector, _q("ssc", "Real"), unit=v.unit)
                used_units.add(v.unit)
            else:
                ET.SubElement(connector, _q("ssc", v.type))
    wiring = ET.SubElement(system, _q("ssd", "Connections"))
    for start, output, end, input_ in connections():
        ET.SubElement(
            wiring,
            _q("ssd", "Connection"),
            startElement=start,
            startConnector=output,
            endElement=end,
            endConnector=input_,
        )
    if scenario is not None:
        bindings = ET.Element(_q("ssd", "ParameterBindings"))
        ET.SubElement(bindings, _q("ssd", "ParameterBinding"), source=f"resources/{scenario}.ssv")
        system.insert(list(system).index(elements), bindings)  # the schema's order: before Elements
    root.append(_units_element("ssd", used_units))
    experiment = ET.SubElement(root, _q("ssd", "DefaultExperiment"), startTime="0.0")
    if scenario is not None:
        experiment.set("stopTime", str(SCENARIOS[scenario].stop_time))
    return root


def parameter_set(scenario: str) -> ET.Element:
    """The scenario's parameter values, named "component.variable", with their units."""
    types = {(c, v.name): v for c, model in COMPONENTS for v in FMUS[model]}
    root = ET.Element(_q("ssv", "ParameterSet"), version="1.0", name=scenario)
    parameters = ET.SubElement(root, _q("ssv", "Parameters"))
    used_units: set[str] = set()
    for name, value in SCENARIOS[scenario].parameters.items():
        component, _, variable = name.partition(".")
        v = types[(component, variable)]
        p = ET.SubElement(parameters, _q("ssv", "Parameter"), name=name)
        if v.type == "Boolean":
            ET.SubElement(p, _q("ssv", "Boolean"), value=str(bool(value)).lower())
        else:
            ET.SubElement(p, _q("ssv", "Real"), value=repr(float(value)), unit=v.unit)
            used_units.add(v.unit)
    root.append(_units_element("ssv", used_units))
    return root


def to_text(element: ET.Element) -> str:
    ET.indent(element)
    return ET.tostring(element, encoding="unicode", xml_declaration=True) + "\n"


def write_ssp_sources(folder: Path = SSP_DIR) -> list[Path]:
    """ssp/SystemStructure.ssd (the system, no bindings) and ssp/<scenario>.ssv."""
    folder.mkdir(parents=True, exist_ok=True)
    written = [folder / "SystemStructure.ssd"]
    written[0].write_text(to_text(system_structure()))
    for name in SCENARIOS:
        path = folder / f"{name}.ssv"
        path.write_text(to_text(parameter_set(name)))
        written.append(path)
    return written


def pack(scenario: str, fmu_dir: Path, dest: Path, sources: Path = SSP_DIR) -> Path:
    """dist/<scenario>.ssp: the SSD binding the scenario's .ssv, the .ssv and the three FMUs."""
    path = dest / f"{scenario}.ssp"
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", to_text(system_structure(scenario)))
        z.write(sources / f"{scenario}.ssv", f"resources/{scenario}.ssv")
        for _, model in COMPONENTS:
            z.write(fmu_dir / f"{model}.fmu", f"resources/{model}.fmu")
    return path
