"""The result table `<out>/cases.csv`: one row per case, appended as each case finishes, read back to
resume a campaign, sorted into case order once complete."""

from __future__ import annotations

import csv
import io
import os
import re
from pathlib import Path

TABLE = "cases.csv"
TEXT_COLUMNS = {"case_id", "status", "error", "worker"}


def text(value) -> str:
    """A value as the table writes it: booleans 1/0, floats as Python's repr (exact), else str."""
    if isinstance(value, bool):
        return str(int(value))
    return repr(value) if isinstance(value, float) else str(value)


def _parse(column: str, field: str):
    if column in TEXT_COLUMNS:
        return field
    try:
        number = float(field)
    except ValueError:
        return field
    return int(field) if re.fullmatch(r"-?\d+", field) else number


def column_rank(scenarios: tuple[str, ...]):
    """The header's order, as a sort key of a column name: the case's axes, its outcome and trim,
    each scenario's figures (in the order of `scenarios`), the wall time."""
    head = ["case", "case_id", "altitude", "airspeed", "mach", "mass"]
    middle = ["status", "passed", "trimmed", "trim_throttle", "thrust_margin", "thrust_margin_ratio"]
    tail = ["wall_time", "worker", "error"]

    def rank(column: str) -> tuple:
        scenario = column.split(".")[0]
        if column in head:
            return (0, head.index(column))
        if column in middle:
            return (2, middle.index(column))
        if column in tail:
            return (4, tail.index(column))
        if scenario in scenarios:
            return (3, scenarios.index(scenario), column.endswith(".wall_time"))
        return (1,)  # a parameter axis

    return rank


class ResultTable:
    """The campaign's CSV: one row per case, appended and flushed as each case finishes.

    The header grows when a row brings new columns (the figures of a scenario appear with its first
    complete run): then the file is rewritten whole, through a temporary file and a rename. A last
    row cut by an interruption is dropped when the table is opened again.

    Parameters
    ----------
    path : Path
        The CSV file; read if it exists.
    rank : callable, optional
        Column name -> sort key of the header (stable: ties keep their order), e.g. `column_rank`.
    """

    def __init__(self, path: Path, rank=None):
        self.path = Path(path)
        self.rank = rank
        self.columns: list[str] = []
        self.rows: list[dict] = []
        if self.path.exists():
            content = self.path.read_text()
            records = list(csv.reader(io.StringIO(content, newline="")))
            if not content.endswith("\n"):  # the last row was being written: cut, maybe inside a field
                records = records[:-1]
            self.columns = records[0] if records else []
            for fields in records[1:]:
                if len(fields) == len(self.columns) and fields[0] != "":
                    self.rows.append({c: _parse(c, v) for c, v in zip(self.columns, fields) if v != ""})
            self._rewrite()

    def done(self) -> dict[str, dict]:
        """case_id -> the last row recorded for it."""
        return {row["case_id"]: row for row in self.rows}

    def append(self, row: dict) -> None:
        """Add a row and write it to the file (the whole file when it brings new columns)."""
        self.rows.append(row)
        new = [c for c in row if c not in self.columns]
        if new:
            self.columns += new
            self._rewrite()
            return
        with self.path.open("a", newline="") as f:
            csv.writer(f).writerow(self._fields(row))
            f.flush()
            os.fsync(f.fileno())

    def sort(self, key) -> None:
        """Rewrite the rows in the order of `key(row)`."""
        self.rows.sort(key=key)
        self._rewrite()

    def _fields(self, row: dict) -> list[str]:
        return ["" if row.get(c) is None else text(row[c]) for c in self.columns]

    def _rewrite(self) -> None:
        if not self.columns:
            return
        if self.rank is not None:
            self.columns.sort(key=self.rank)
        temporary = self.path.with_suffix(".tmp")
        with temporary.open("w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(self.columns)
            writer.writerows(self._fields(row) for row in self.rows)
            f.flush()
            os.fsync(f.fileno())
        os.replace(temporary, self.path)
