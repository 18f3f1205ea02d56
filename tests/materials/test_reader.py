"""Reading test-machine files: the mess real exports carry, and every malformed file named."""

from __future__ import annotations

import numpy as np
import pytest

from visco_gym.materials.reader import read_test

GBK_HEADER = "时间,位移,力"  # "time, displacement, force", as a Chinese machine writes it


def _write(path, text: str, encoding: str = "utf-8", newline: str = "\n") -> str:
    path.write_bytes(text.replace("\n", newline).encode(encoding))
    return str(path)


def test_a_gbk_export_with_units_row_quotes_crlf_and_duplicates(tmp_path):
    """The layout of the measured VHB 4910 file: a GBK header, a units row, quoted numbers,
    CRLF, blank lines, a duplicated timestamp (its rows averaged); columns by name and by
    position agree; units converted to SI (ms, mm, kN here)."""
    rows = ['"0","0.0","0.0010"', '"20","0.5","0.0020"', '"40","1.0","0.0030"']
    rows += ['"40","1.2","0.0050"', "", '"60","1.5","0.0040"']
    text = "\n".join([GBK_HEADER, "(ms),(mm),(kN)", *rows]) + "\n\n"
    path = _write(tmp_path / "machine.csv", text, "gbk", "\r\n")
    by_name = read_test(path, ("时间", "位移", "力"), ("ms", "mm", "kN"))
    by_position = read_test(path, (1, "2", 3), ("ms", "mm", "kN"))
    assert by_name.header == ("时间", "位移", "力") and by_name.merged == 1
    assert np.allclose(by_name.time, [0.0, 0.02, 0.04, 0.06])
    assert np.allclose(by_name.displacement, [0.0, 0.5e-3, 1.1e-3, 1.5e-3])  # 40 ms: the mean
    assert np.allclose(by_name.force, [1.0, 2.0, 4.0, 4.0])
    for key in ("time", "displacement", "force"):
        assert np.array_equal(getattr(by_name, key), getattr(by_position, key))


def test_utf8_with_bom_semicolons_and_no_header(tmp_path):
    text = "\ufeff0;0;0\n1;0.1;2\n2;0.2;4\n3;0.2;3\n"
    data = read_test(_write(tmp_path / "plain.txt", text), (1, 2, 3), ("s", "m", "N"))
    assert data.header == () and np.allclose(data.force, [0, 2, 4, 3])
    assert np.allclose(data.displacement, [0, 0.1, 0.2, 0.2])


GOOD = [GBK_HEADER, "(s),(mm),(N)", '"0.00","0.0","0.0"', '"0.02","0.5","0.1"']

MALFORMED = {  # body lines -> the message's row and column
    "a non-numeric cell": (
        [*GOOD, '"0.04","abc","0.2"'],
        r"row 5, column 2 \(displacement\): 'abc' is not a finite number",
    ),
    "a NaN cell": ([*GOOD, '"0.04","1.0","nan"'], r"row 5, column 3 \(force\): 'nan'"),
    "an infinite cell": ([*GOOD, '"0.04","inf","0.2"'], r"row 5, column 2 \(displacement\)"),
    "time going back": (
        [*GOOD, '"0.01","1.0","0.2"'],
        r"row 5, column 1 \(time\): time goes back from 0.02 to 0.01",
    ),
    "a short row": ([*GOOD, '"0.04","1.0"'], r"row 5 has no column 3 \(force\)"),
    "an empty cell": ([*GOOD, '"0.04",,"0.2"'], r"row 5, column 2 \(displacement\): ''"),
    "text among the first rows": (
        [GBK_HEADER, '"0.00","x","0.0"', '"0.02","0.5","0.1"'],
        r"row 2, column 2: 'x' is not a number",
    ),
    "units that disagree": (
        [GBK_HEADER, "(s),(m),(N)", '"0.00","0.0","0.0"'],
        r"row 2, column 2 \(displacement\): the file's unit is 'm', the units given say 'mm'",
    ),
    "a column name not in the header": (GOOD, r"no column named 'time'; the header has"),
    "only a header": ([GBK_HEADER, "(s),(mm),(N)"], "no row of numbers"),
    "an empty file": ([], "the file is empty"),
    "blank lines only": (["", "  ", ""], "the file is empty"),
}


@pytest.mark.parametrize("case", sorted(MALFORMED))
def test_a_malformed_file_is_a_value_error_naming_row_and_column(tmp_path, case):
    lines, message = MALFORMED[case]
    path = _write(tmp_path / "bad.csv", "\n".join(lines), "gbk", "\r\n")
    columns = ("time", "displacement", "force") if "name" in case else (1, 2, 3)
    with pytest.raises(ValueError, match=message):
        read_test(path, columns, ("s", "mm", "N"))


@pytest.mark.parametrize(
    "columns, units, message",
    [
        ((1, 2), ("s", "mm", "N"), "columns must give time, displacement and force"),
        ((1, 1, 2), ("s", "mm", "N"), "name the same column twice"),
        ((0, 1, 2), ("s", "mm", "N"), "positions count from 1"),
        ((1, 2, 3), ("s", "inch", "N"), "unit of displacement must be one of"),
        ((1, 2, 3), ("s", "mm"), "three units"),
    ],
)
def test_bad_arguments_are_named(tmp_path, columns, units, message):
    path = _write(tmp_path / "ok.csv", "\n".join(GOOD), "gbk")
    with pytest.raises(ValueError, match=message):
        read_test(path, columns, units)


def test_undecodable_bytes_and_a_missing_file(tmp_path):
    bad = tmp_path / "binary.csv"
    bad.write_bytes(b"\xff\xfe\x00\x81\x30\x81\x30\xff")  # neither UTF-8 nor GB18030
    with pytest.raises(ValueError, match="neither UTF-8 nor GB18030"):
        read_test(bad)
    with pytest.raises(ValueError, match="cannot read"):
        read_test(tmp_path / "missing.csv")
