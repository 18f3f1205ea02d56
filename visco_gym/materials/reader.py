"""Read a test machine's export: time, displacement and force columns, in SI units.

Test machines write CSV-like text with local habits: a header in the operator's language
(UTF-8, or GBK/GB18030 on Chinese machines), a row of units under it, quoted numbers, CRLF line
ends, blank lines, a timestamp written twice where the controller logged two events in one
tick. :func:`read_test` reads all of these; anything it cannot read unambiguously is a
``ValueError`` that names the file's row (counted from 1, as an editor shows it) and column.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

QUANTITIES = ("time", "displacement", "force")
UNITS = {  # unit -> factor to SI, per quantity
    "time": {"s": 1.0, "ms": 1e-3, "min": 60.0},
    "displacement": {"m": 1.0, "mm": 1e-3, "um": 1e-6},
    "force": {"N": 1.0, "kN": 1e3, "mN": 1e-3},
}
ENCODINGS = ("utf-8-sig", "gb18030")  # GB18030 is a superset of GBK and GB2312


@dataclass(frozen=True)
class TestData:
    """A test's samples in SI units: ``time`` (s), ``displacement`` (m), ``force`` (N).

    ``merged`` counts the rows merged into their neighbour for a duplicated timestamp;
    ``header`` is the file's column names (empty when it has none).
    """

    time: np.ndarray
    displacement: np.ndarray
    force: np.ndarray
    merged: int = 0
    header: tuple = ()

    __test__ = False  # not a pytest test class despite its name


def parse_units(text: str) -> tuple[str, str, str]:
    """Return the units of ``"s,mm,N"`` (time, displacement, force), each checked."""
    parts = [p.strip() for p in str(text).split(",")]
    if len(parts) != 3:
        raise ValueError(f"units must name three units (time,displacement,force), got {text!r}")
    for quantity, unit in zip(QUANTITIES, parts, strict=True):
        if unit not in UNITS[quantity]:
            raise ValueError(
                f"unit of {quantity} must be one of {sorted(UNITS[quantity])}, got {unit!r}"
            )
    return tuple(parts)


def _decode(raw: bytes, path) -> str:
    for encoding in ENCODINGS:
        try:
            return raw.decode(encoding)
        except UnicodeDecodeError:
            continue
    raise ValueError(f"{path}: neither UTF-8 nor GB18030 text")


def _number(cell: str) -> float | None:
    """Return the cell's number (quotes and spaces stripped), None when it is not one."""
    text = cell.strip().strip('"').strip("'").strip()
    try:
        return float(text)
    except ValueError:
        return None


def _unit_token(cell: str) -> str:
    return cell.strip().strip('"').strip().strip("()[]").strip()


def read_test(path, columns=("time", "displacement", "force"), units=("s", "mm", "N")) -> TestData:
    """Read the time, displacement and force columns of a test-machine file, in SI units.

    Parameters
    ----------
    path : str or Path
        A text file of comma-, semicolon- or tab-separated values.
    columns : sequence of three str or int
        Where time, displacement and force are: each a header name (matched without case or
        surrounding quotes) or a position counted from 1.
    units : sequence of three str
        Their units in the file (``s``/``ms``/``min``, ``m``/``mm``/``um``, ``N``/``kN``/``mN``).
        A units row under the header (``(s),(mm),(N)``) is checked against them.

    Returns
    -------
    TestData
        Rows in the file's order, rows with the time of the row before merged into it (the
        mean of their values).

    Raises
    ------
    ValueError
        An empty file, a missing column, a cell that is not a finite number, time going back,
        or units that disagree with the file's units row: naming the row and the column.
    """
    path = Path(path)
    if len(columns) != 3:
        raise ValueError(f"columns must give time, displacement and force, got {list(columns)!r}")
    units = parse_units(",".join(units))
    try:
        raw = path.read_bytes()
    except OSError as error:
        raise ValueError(f"cannot read {str(path)!r}: {error.strerror}") from None
    text = _decode(raw, path)
    lines = text.splitlines()
    numbered = [(i + 1, line) for i, line in enumerate(lines) if line.strip()]
    if not numbered:
        raise ValueError(f"{path}: the file is empty")
    try:
        dialect = csv.Sniffer().sniff("\n".join(line for _, line in numbered[:20]), ",;\t")
        delimiter = dialect.delimiter
    except csv.Error:
        delimiter = ","
    head = numbered[:64]  # the header rows are among the first
    parsed = csv.reader((line for _, line in head), delimiter=delimiter)
    rows = [(number, cells) for (number, _), cells in zip(head, parsed, strict=True)]
    # leading rows that are not all numbers: the header, then a units row
    first_data = next(
        (k for k, (_, cells) in enumerate(rows) if all(_number(c) is not None for c in cells)),
        None,
    )
    if first_data is None:
        raise ValueError(f"{path}: no row of numbers (only headers?)")
    preamble = rows[:first_data]
    for number, cells in preamble:  # a header names; a row with some numbers is bad data
        if any(_number(c) is not None for c in cells):
            bad = next(j for j, c in enumerate(cells) if _number(c) is None)
            raise ValueError(
                f"{path}: row {number}, column {bad + 1}: {cells[bad].strip()!r} is not a number"
            )
    header = tuple(c.strip().strip('"').strip() for c in preamble[0][1]) if preamble else ()
    positions = [_position(c, header, path) for c in columns]
    if len(set(positions)) != 3:
        raise ValueError(f"{path}: columns {list(columns)!r} name the same column twice")
    if len(preamble) >= 2:  # a units row: checked against the units given
        _check_units_row(preamble[1], positions, units, path)
    body = numbered[first_data:]
    try:  # numpy's C parser for the common case; a failure is located row by row below
        data = np.loadtxt(
            [line for _, line in body],
            delimiter=delimiter,
            quotechar='"',
            usecols=positions,
            ndmin=2,
        )
        ok = bool(np.isfinite(data).all())
    except ValueError:
        ok = False
    if not ok:
        cells = csv.reader((line for _, line in body), delimiter=delimiter)
        data = np.array(
            [
                _row_values(number, row, positions, path)
                for (number, _), row in zip(body, cells, strict=True)
            ]
        )
    numbers = [number for number, _ in body]
    time = data[:, 0]
    back = np.flatnonzero(np.diff(time) < 0)
    if back.size:
        k = int(back[0]) + 1
        raise ValueError(
            f"{path}: row {numbers[k]}, column {positions[0] + 1} (time): time goes back "
            f"from {time[k - 1]} to {time[k]}"
        )
    # duplicated timestamps: one sample, the mean of the rows that share it
    unique, start, count = np.unique(time, return_index=True, return_counts=True)
    sums = np.add.reduceat(data, start, axis=0)
    merged_data = sums / count[:, None]
    factors = [UNITS[q][u] for q, u in zip(QUANTITIES, units, strict=True)]
    si = merged_data * np.array(factors)
    return TestData(si[:, 0], si[:, 1], si[:, 2], int(len(time) - len(unique)), header)


def _row_values(number: int, cells: list, positions: list, path) -> list[float]:
    """Return one row's values, or the ValueError naming its bad cell."""
    values = []
    for position, quantity in zip(positions, QUANTITIES, strict=True):
        if position >= len(cells):
            raise ValueError(f"{path}: row {number} has no column {position + 1} ({quantity})")
        value = _number(cells[position])
        if value is None or not math.isfinite(value):
            raise ValueError(
                f"{path}: row {number}, column {position + 1} ({quantity}): "
                f"{cells[position].strip()!r} is not a finite number"
            )
        values.append(value)
    return values


def _position(column, header: tuple, path) -> int:
    """Return the 0-based index of a column given by header name or 1-based position."""
    if isinstance(column, int | np.integer) and not isinstance(column, bool):
        position = int(column)
    elif isinstance(column, str) and column.strip().isdigit():
        position = int(column.strip())
    else:
        name = str(column).strip().lower()
        matches = [i for i, h in enumerate(header) if h.lower() == name]
        if not matches:
            raise ValueError(
                f"{path}: no column named {column!r}; the header has {list(header)!r} "
                "(give a name from it or a position counted from 1)"
            )
        return matches[0]
    if position < 1:
        raise ValueError(f"{path}: column positions count from 1, got {column!r}")
    return position - 1


def _check_units_row(row, positions, units, path) -> None:
    number, cells = row
    for position, quantity, unit in zip(positions, QUANTITIES, units, strict=True):
        if position >= len(cells):
            continue
        token = _unit_token(cells[position])
        known = {u.lower(): u for u in UNITS[quantity]}
        if token.lower() in known and known[token.lower()] != unit:
            raise ValueError(
                f"{path}: row {number}, column {position + 1} ({quantity}): the file's unit is "
                f"{token!r}, the units given say {unit!r}"
            )
