"""The mode tables printed in docs/models.md are what the code computes today.

They were produced by an earlier version of sus and serve as the regression check of every
restructuring: frequencies to the 6 significant digits printed, Q to the 3 printed, and
the dominant coordinates with their amplitudes to the 3 decimals printed.
"""

import re
from pathlib import Path

import pytest

import sus_cli

DOC = Path(__file__).resolve().parents[1] / "docs" / "models.md"


def tables() -> dict[str, list[dict]]:
    out, name = {}, None
    for line in DOC.read_text(encoding="utf-8").splitlines():
        heading = re.match(r"^### (\S+) \((\d+) modes\)", line)
        if heading:
            name = heading.group(1)
            out[name] = []
            continue
        row = re.match(r"^\| (\d+) \| ([^|]+) \| ([^|]+) \| ([^|]*) \|$", line)
        if name and row:
            dominant = re.findall(r"(\S+?)\(([-+][0-9.]+)\)", row.group(4))
            out[name].append({"index": int(row.group(1)), "frequency": row.group(2).strip(),
                              "q": row.group(3).strip(), "dominant": dominant})
    return out


TABLES = tables()


def test_the_doc_has_every_bundled_model():
    assert set(TABLES) == set(sus_cli.bundled_models())
    assert all(len(rows) > 0 for rows in TABLES.values())


@pytest.mark.parametrize("name", sorted(TABLES))
def test_mode_table_is_unchanged(name):
    modes = sus_cli.load_model(name).modes()
    rows = TABLES[name]
    assert len(rows) == len(modes)
    for row, mode in zip(rows, modes):
        assert row["index"] == mode.index
        if row["frequency"].startswith("0 (free)"):
            assert mode.zero
            continue
        assert f"{mode.frequency:.6g}" == row["frequency"], (name, mode.index)
        if row["q"] not in ("–", "-"):
            assert f"{mode.q:.3g}" == row["q"], (name, mode.index)
        for coordinate, amplitude in row["dominant"]:
            assert abs(mode.amplitude(coordinate) - float(amplitude)) <= 5.01e-4, (name, mode.index, coordinate)
