"""Shared fixtures: the repository, the CLI binary the arrays are checked against, and a
reader of the CLI's CSV files.

The CLI is `$LIEPLAN_BIN`, else `$CARGO_TARGET_DIR/release/lieplan`, else
`target/release/lieplan` (scripts/test.sh builds it with `cargo test --release` and sets
LIEPLAN_BIN). A test that needs it and cannot find it fails: it never passes untested.
"""

from __future__ import annotations

import csv
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
INTS = {"k", "section"}
STRINGS = {"phase"}


def _cli() -> Path:
    candidates = []
    if os.environ.get("LIEPLAN_BIN"):
        candidates.append(Path(os.environ["LIEPLAN_BIN"]))
    if os.environ.get("CARGO_TARGET_DIR"):
        candidates.append(Path(os.environ["CARGO_TARGET_DIR"]) / "release" / "lieplan")
    candidates.append(REPO / "target" / "release" / "lieplan")
    for c in candidates:
        if c.is_file():
            return c
    pytest.fail(
        "no lieplan CLI to compare with: set LIEPLAN_BIN or run `cargo build --release` "
        f"(looked at {', '.join(map(str, candidates))})"
    )


@pytest.fixture(scope="session")
def cli():
    """Runs the CLI; returns the CompletedProcess (text)."""
    binary = _cli()

    def run(*args: str, check: bool = True) -> subprocess.CompletedProcess:
        p = subprocess.run([str(binary), *args], capture_output=True, text=True, cwd=REPO)
        if check and p.returncode != 0:
            raise AssertionError(f"lieplan {' '.join(args)} failed: {p.stderr}")
        return p

    return run


def read_csv(path: Path) -> dict:
    """The columns of a CSV of the CLI, each value parsed by Python's float (correctly
    rounded: ryu's shortest text reads back to the very f64 that was printed)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    columns = {}
    for i, name in enumerate(header):
        values = [r[i] for r in body]
        if name in INTS:
            columns[name] = np.array([int(v) for v in values], dtype=np.int64)
        elif name in STRINGS:
            columns[name] = np.array(values)
        else:
            columns[name] = np.array([float(v) for v in values], dtype=np.float64)
    return columns


def assert_same_columns(arrays: dict, table: dict, where: str) -> None:
    """Every CSV column is in `arrays`, same dtype kind, value for value (bits included:
    -0.0 is not 0.0, NaN matches NaN)."""
    for name, expected in table.items():
        assert name in arrays, f"{where}: no array {name!r}"
        got = arrays[name]
        assert got.shape == expected.shape, f"{where}: {name} has shape {got.shape}, the CSV {expected.shape}"
        if expected.dtype.kind == "f":
            assert got.dtype == np.float64, f"{where}: {name} is {got.dtype}"
            same = (got.view(np.int64) == expected.view(np.int64)) | (np.isnan(got) & np.isnan(expected))
            bad = np.flatnonzero(~same)
            assert bad.size == 0, (
                f"{where}: {name} differs at {bad.size} rows, first k = {bad[0]}: "
                f"{got[bad[0]]!r} != {expected[bad[0]]!r}"
            )
        else:
            np.testing.assert_array_equal(got, expected, err_msg=f"{where}: {name}")
