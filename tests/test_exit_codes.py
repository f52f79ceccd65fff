"""The exit codes are written once (tecs_cosim.exit_codes): `--help` and the README list that table,
and the commands return its names, never a bare number."""

import ast
import re
from pathlib import Path

import pytest

from tecs_cosim import cli
from tecs_cosim.exit_codes import MEANINGS, help_text, markdown_table

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "tecs_cosim"
COMMAND_MODULES = (
    *sorted(p.relative_to(PACKAGE).as_posix() for p in (PACKAGE / "cli").glob("*.py")),
    "campaign/cli.py",
    "golden_command.py",
)


def test_the_readme_carries_the_table_current():
    readme = (ROOT / "README.md").read_text()
    assert markdown_table() in readme, "regenerate the README's table: tecs_cosim.exit_codes.markdown_table()"


def test_every_exit_code_the_readme_names_for_an_error_is_in_the_table():
    readme = (ROOT / "README.md").read_text()
    section = readme[readme.index("## When something is wrong") :]
    table = section[section.index("| case | message") :].split("\n\n", 1)[0]
    codes = {int(row.rsplit("|", 2)[1]) for row in table.splitlines()[2:]}
    assert codes and codes <= set(MEANINGS), codes - set(MEANINGS)


def test_help_ends_with_the_table(capsys):
    with pytest.raises(SystemExit) as done:
        cli.main(["--help"])
    assert done.value.code == 0
    printed = " ".join(capsys.readouterr().out.split())
    assert printed.endswith(" ".join(help_text().split()))
    for code in MEANINGS:
        assert f"; {code} " in help_text() or help_text().startswith(f"exit codes: {code} ")


@pytest.mark.parametrize("module", COMMAND_MODULES)
def test_the_commands_return_no_bare_exit_code(module):
    source = (PACKAGE / module).read_text()
    bare = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Return) and node.value is not None:
            value = node.value
            returned = value.elts if isinstance(value, ast.Tuple) else [value]  # (exit code, ...) too
            for item in returned:
                for leaf in [item.body, item.orelse] if isinstance(item, ast.IfExp) else [item]:
                    if isinstance(leaf, ast.Constant) and type(leaf.value) is int:
                        bare.append(f"{module}:{leaf.lineno}: return {leaf.value}")
    assert not bare, bare
    assert not re.search(r"\bEXIT_[A-Z]+\s*=", source), "a second table of exit codes"


@pytest.mark.parametrize(("scenario", "needed"), [("engine-failure", 900), ("resilience", 1500)])
def test_a_run_shorter_than_the_requirements_windows_is_not_judged(fmu_dir, tmp_path, capsys, scenario, needed):
    """Not a bug (exit 3, as it was: a reduction over an empty window) but a run its requirements
    cannot judge: exit 1, saying why, the results written."""
    code = cli.main(["run", scenario, "--dist", str(fmu_dir), "--stop-time", "20", "--out", str(tmp_path)])
    assert code == 1
    assert f"the requirements of {scenario} judge runs of at least {needed} s, not of 20 s" in capsys.readouterr().err
    assert (tmp_path / f"{scenario}.csv").is_file()
