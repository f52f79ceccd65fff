"""The SSP sources and packages: schema-valid, current, wired component to component with units."""

import zipfile
from pathlib import Path

import pytest
from fmpy.ssp.ssd import read_ssd, read_ssv

from tecs_cosim import ssp
from tecs_cosim.contract import FMUS
from tecs_cosim.scenarios import SCENARIOS

SSP_SOURCES = Path(__file__).resolve().parents[2] / "ssp"  # committed in the repository


def test_committed_ssp_sources_are_current():
    for relative, text in ssp.source_files().items():
        committed = SSP_SOURCES / relative
        assert committed.exists(), f"{relative} is missing: run `tecs-cosim write-ssp`"
        assert committed.read_text() == text, f"{relative} is stale: run `tecs-cosim write-ssp`"


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_package_validates_and_binds_its_parameter_sets(fmu_dir, name):
    package = fmu_dir / f"{name}.ssp"
    ssd = read_ssd(str(package), validate=True)  # the SSP 1.0 schema fmpy ships
    assert [e.name for e in ssd.system.elements] == [c for c, _ in ssp.components(name)]
    assert ssd.system.connectors == [], "no system-level connectors (libcosim and Ecos refuse them)"
    bound = {}
    for element in ssd.system.elements:
        for binding in element.parameterBindings:
            parameter_set = read_ssv(str(package), resource=binding.source, validate=True)
            assert parameter_set.name == name
            bound.update({f"{element.name}.{p.name}": p for p in parameter_set.parameters})
    assert set(bound) == set(SCENARIOS[name].parameters)
    with zipfile.ZipFile(package) as z:
        names = set(z.namelist())
    assert {f"resources/{model}.fmu" for _, model in ssp.components(name)} <= names


def test_every_input_is_wired_to_an_output_of_the_same_unit():
    units = {(c, v.name): v.unit for c, model in ssp.COMPONENTS for v in FMUS[model]}
    wired_inputs = set()
    for start, output, end, input_ in ssp.connections():
        assert start != end
        assert units[(start, output)] == units[(end, input_)], (start, output, end, input_)
        wired_inputs.add((end, input_))
    inputs = {(c, v.name) for c, model in ssp.COMPONENTS for v in FMUS[model] if v.causality == "input"}
    assert wired_inputs == inputs
