"""The result table: its header grows with new columns, a row cut by an interruption is dropped."""

import csv
from pathlib import Path

from tecs_cosim.campaign.table import ResultTable


def _read(path: Path) -> list[dict]:
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def test_the_table_grows_its_header_and_drops_a_cut_last_row(tmp_path):
    table = ResultTable(tmp_path / "t.csv")
    table.append({"case_id": "a", "status": "failed", "error": "no trim"})
    table.append({"case_id": "b", "status": "ok", "x": 1.5, "flag": True})
    assert _read(tmp_path / "t.csv") == [
        {"case_id": "a", "status": "failed", "error": "no trim", "x": "", "flag": ""},
        {"case_id": "b", "status": "ok", "error": "", "x": "1.5", "flag": "1"},
    ]
    for cut in ("c,ok,", 'c,failed,,2.5,"1'):  # cut short; cut inside the last field (all fields there)
        text = (tmp_path / "t.csv").read_text()
        (tmp_path / "t.csv").write_text(text + cut)
        again = ResultTable(tmp_path / "t.csv")
        assert list(again.done()) == ["a", "b"] and again.done()["b"]["x"] == 1.5
        assert again.done()["a"]["case_id"] == "a" and isinstance(again.done()["b"]["case_id"], str)
        assert (tmp_path / "t.csv").read_text() == text
