"""lieplan.Streamer against the CLI's lieplan stream: a planned folder streamed as a dry run
(lieplan's simulated controller) ends done with every tick and writes the record the CLI
writes (the same header, one row per answer, every tick commanded once in order, equal to the
folder's joints); a folder that is not one whole run, and bad options, raise lieplan.Error."""

from __future__ import annotations

import csv
import math
import shutil

import pytest

import lieplan
from conftest import REPO, read_csv

HEADER = (
    "seq,t_recv_s,t_send_s,k,q1_cmd,q2_cmd,q3_cmd,q4_cmd,q5_cmd,q6_cmd,track_mm_cmd,"
    "rotary_deg_cmd,q1,q2,q3,q4,q5,q6,track_mm,rotary_deg,latency_ms"
)


@pytest.fixture(scope="module")
def planned(cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("stream") / "out"
    cli("plan", str(REPO / "examples" / "blade-section" / "blade-section.toml"), "--out", str(out), "--no-report")
    return out


def test_a_dry_run_streams_every_tick_and_records_them(planned, tmp_path):
    streamer = lieplan.Streamer(planned)
    joints = read_csv(planned / "joints.csv")
    assert len(streamer) == len(joints["k"])
    assert streamer.period_s == 0.001
    record = tmp_path / "record.csv"
    outcome = streamer.stream(dry_run=True, record=record)
    assert outcome["outcome"] == "done", outcome
    assert outcome["ticks"] == len(streamer)
    assert outcome["message"] == f"streamed {len(streamer)} ticks"
    with open(record, newline="") as f:
        rows = list(csv.reader(f))
    assert ",".join(rows[0]) == HEADER
    assert len(rows) - 1 == outcome["answered"]
    commanded = [r for r in rows[1:] if r[3] != ""]
    ks = [int(r[3]) for r in commanded]
    # every tick once in order, then the last held until the simulated arm settles
    n = len(streamer)
    assert ks[:n] == list(range(n))
    assert all(k == n - 1 for k in ks[n:])
    for r, k in zip(commanded[:n:97], range(0, n, 97)):
        for j in range(6):
            # the wire's degrees back in radians: within a few ulps of the table
            assert math.isclose(float(r[4 + j]), joints[f"q{j + 1}"][k], rel_tol=1e-14, abs_tol=1e-15)


def test_a_parquet_record_is_the_csv_record_read_by_pyarrow(planned, tmp_path):
    """The same dry run (deterministic: compressed time, the simulated arm) recorded as CSV
    and as Parquet: pyarrow reads the CSV's columns, in order, seq int64, the rest float64,
    k and the axes' columns null where the CSV's cells are empty, every value but the times
    and latencies bit for bit; the partial CSV is gone."""
    pq = pytest.importorskip("pyarrow.parquet")
    streamer = lieplan.Streamer(planned)
    as_csv, as_parquet = tmp_path / "r.csv", tmp_path / "r.parquet"
    assert streamer.stream(dry_run=True, record=as_csv)["outcome"] == "done"
    assert streamer.stream(dry_run=True, record=as_parquet, record_format="parquet")["outcome"] == "done"
    assert not (tmp_path / "r.parquet.partial.csv").exists()
    table = pq.read_table(as_parquet)
    assert ",".join(table.column_names) == HEADER
    with open(as_csv, newline="") as f:
        rows = list(csv.reader(f))[1:]
    assert table.num_rows == len(rows)
    assert str(table.schema.field("seq").type) == "int64"
    timing = {"t_recv_s", "t_send_s", "latency_ms"}
    for i, name in enumerate(table.column_names):
        values = table.column(name).to_pylist()
        if name == "seq":
            assert values == [int(r[0]) for r in rows]
            continue
        assert str(table.schema.field(name).type) == "double", name
        if name in timing:
            assert all(math.isfinite(v) for v in values), name
            continue
        expected = [None if r[i] == "" else float(r[i]) for r in rows]
        assert values == expected, name


def test_a_plan_in_memory_streams_as_its_folder(planned, tmp_path):
    plan = lieplan.plan(REPO / "examples" / "blade-section" / "blade-section.toml")
    streamer = plan.streamer()
    assert len(streamer) == len(lieplan.Streamer(planned)) and streamer.period_s == 0.001
    in_memory, from_folder = tmp_path / "m.csv", tmp_path / "f.csv"
    assert streamer.stream(dry_run=True, record=in_memory)["outcome"] == "done"
    assert lieplan.Streamer(planned).stream(dry_run=True, record=from_folder)["outcome"] == "done"
    commanded = lambda p: [r[3:12] for r in csv.reader(open(p, newline=""))]
    assert commanded(in_memory) == commanded(from_folder)


def test_a_folder_that_is_not_one_run_and_bad_options_raise(planned, tmp_path):
    with pytest.raises(lieplan.Error, match="manifest|lieplan-files|not a folder|No such"):
        lieplan.Streamer(tmp_path / "nothing-here")
    broken = tmp_path / "broken"
    shutil.copytree(planned, broken)
    with open(broken / "joints.csv", "a") as f:
        f.write("\n")
    with pytest.raises(lieplan.Error, match="joints.csv"):
        lieplan.Streamer(broken)
    streamer = lieplan.Streamer(planned)
    with pytest.raises(lieplan.Error, match="timeout_ms = NaN"):
        streamer.stream(dry_run=True, timeout_ms=float("nan"))
    with pytest.raises(lieplan.Error, match="listen"):
        streamer.stream(listen="not-an-address")
    with pytest.raises(lieplan.Error, match="record_format"):
        streamer.stream(dry_run=True, record=tmp_path / "r", record_format="json")
