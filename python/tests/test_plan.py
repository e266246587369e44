"""lieplan.plan, lieplan.scan, lieplan.demo and lieplan.profile against the CLI: the arrays
equal the CSV files `lieplan plan|scan|demo` writes, value for value (ryu's shortest text
reads back to the same f64), the summary equals summary.json, a dict config equals its TOML,
and every invalid config raises lieplan.Error with the CLI's one-line message."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import numpy as np
import pytest

import lieplan
from conftest import REPO, assert_same_columns, read_csv

EXAMPLES = sorted(REPO.glob("examples/*/*.toml"))
PLANS = [p for p in EXAMPLES if "sections" not in tomllib.loads(p.read_text())]
SCANS = [p for p in EXAMPLES if "sections" in tomllib.loads(p.read_text())]
INVALID = sorted((REPO / "tests" / "data").glob("invalid_*.toml"))


def test_the_examples_are_found():
    assert len(PLANS) >= 5 and len(SCANS) >= 2, (PLANS, SCANS)
    assert len(INVALID) >= 14


@pytest.fixture(scope="module")
def demo_out(cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("demo") / "out"
    cli("demo", "--out", str(out), "--no-report")
    return out


def test_demo_equals_the_cli(demo_out):
    plan = lieplan.demo()
    assert plan.methods == ["lie-algebra", "geodesic", "euler-xyz"]
    assert_same_columns(plan.ticks, read_csv(demo_out / "trajectory-lie-algebra.csv"), "demo")
    assert_same_columns(plan.ticks, read_csv(demo_out / "joints.csv"), "demo joints")
    for rival in ["geodesic", "euler-xyz"]:
        assert_same_columns(plan.rival(rival), read_csv(demo_out / f"trajectory-{rival}.csv"), rival)
    assert plan.summary == json.loads((demo_out / "summary.json").read_text())


def test_demo_arrays_have_their_shapes():
    t = lieplan.demo().ticks
    n = len(t["k"])
    assert n == 11050
    assert t["k"].dtype == np.int64 and t["t"].dtype == np.float64
    assert t["rotation"].shape == (n, 3, 3) and t["joints"].shape == (n, 6)
    np.testing.assert_array_equal(t["rotation"][:, 0, 1], t["r12"])
    np.testing.assert_array_equal(t["joints"][:, 4], t["q5"])
    assert "joints" not in lieplan.demo().rival("geodesic")


@pytest.fixture(scope="module")
def plan_outs(cli, tmp_path_factory):
    outs = {}
    for config in PLANS:
        out = tmp_path_factory.mktemp(config.stem) / "out"
        cli("plan", str(config), "--out", str(out), "--no-report")
        outs[config] = out
    return outs


@pytest.mark.parametrize("config", PLANS, ids=lambda p: p.stem)
def test_every_example_plan_equals_the_cli(config, plan_outs):
    out = plan_outs[config]
    plan = lieplan.plan(config)
    assert_same_columns(plan.ticks, read_csv(out / "trajectory.csv"), config.name)
    if (out / "joints.csv").exists():
        assert_same_columns(plan.ticks, read_csv(out / "joints.csv"), f"{config.name} joints")
    else:
        assert "joints" not in plan.ticks
    for rival in plan.methods[1:]:
        assert_same_columns(plan.rival(rival), read_csv(out / f"trajectory-{rival}.csv"), rival)
    assert plan.summary == json.loads((out / "summary.json").read_text())


@pytest.mark.parametrize("config", PLANS, ids=lambda p: p.stem)
def test_a_dict_or_text_config_equals_its_toml_file(config):
    from_file = lieplan.plan(config)
    as_dict = lieplan.plan(tomllib.loads(config.read_text()), base_dir=config.parent)
    as_text = lieplan.plan(config.read_text(), base_dir=config.parent)
    for other in [as_dict, as_text]:
        assert other.summary == from_file.summary
        assert other.ticks.keys() == from_file.ticks.keys()
        for name, values in from_file.ticks.items():
            np.testing.assert_array_equal(other.ticks[name], values, err_msg=name)


@pytest.fixture(scope="module")
def scan_outs(cli, tmp_path_factory):
    outs = {}
    for config in SCANS:
        out = tmp_path_factory.mktemp(config.stem) / "out"
        cli("scan", str(config), "--out", str(out))
        outs[config] = out
    return outs


@pytest.mark.parametrize("config", SCANS, ids=lambda p: p.stem)
def test_every_example_scan_equals_the_cli(config, scan_outs):
    out = scan_outs[config]
    scan = lieplan.scan(config)
    table = read_csv(out / "scan.csv")
    assert_same_columns(scan.ticks, table, config.name)
    assert scan.ticks["phase"].dtype.kind == "U"
    assert set(scan.ticks["phase"]) <= {"scan", "retract", "transit", "approach"}
    assert scan.ticks["rotation"].shape == (len(table["k"]), 3, 3)
    assert scan.summary == json.loads((out / "summary.json").read_text())
    as_dict = lieplan.scan(tomllib.loads(config.read_text()), base_dir=config.parent)
    assert as_dict.summary == scan.summary
    np.testing.assert_array_equal(as_dict.ticks["rotation"], scan.ticks["rotation"])


@pytest.mark.parametrize("config", INVALID, ids=lambda p: p.stem)
def test_every_invalid_config_raises_the_cli_message(config, cli, tmp_path):
    p = cli("plan", str(config), "--out", str(tmp_path / "out"), check=False)
    assert p.returncode == 1, p.stderr
    line = p.stderr.strip()
    assert line.startswith("error: ") and "\n" not in line, line
    with pytest.raises(lieplan.Error) as e:
        lieplan.plan(config)
    assert str(e.value) == line[len("error: "):]
    # the `# expect:` text tests/cli.rs checks is in it too
    expect = config.read_text().splitlines()[0].removeprefix("# expect: ")
    assert expect in str(e.value)


def test_errors_name_text_and_dict_configs():
    text = (REPO / "tests/data/invalid_unknown_key.toml").read_text()
    with pytest.raises(lieplan.Error, match=r"^x[/\\]<toml text>:\d+:\d+: unknown field"):
        lieplan.plan(text, base_dir="x")
    config = tomllib.loads((REPO / "examples/blade-section/blade-section.toml").read_text())
    config["motion"]["max_velocity_mm_s"] = -1.0
    with pytest.raises(lieplan.Error, match=r"<dict config>.*max_velocity_mm_s"):
        lieplan.plan(config, base_dir=REPO / "examples/blade-section")
    config["motion"]["max_velocity_mm_s"] = float("nan")
    with pytest.raises(lieplan.Error, match="not plain TOML data"):
        lieplan.plan(config)
    with pytest.raises(lieplan.Error, match="a scan config"):
        lieplan.plan(SCANS[0])
    with pytest.raises(TypeError):
        lieplan.plan(42)


def test_write_gives_the_cli_files(tmp_path, plan_outs):
    config = PLANS[0]
    written = lieplan.plan(config).write(tmp_path / "out", report=False)
    names = sorted(Path(p).name for p in written)
    assert "summary.json" in names and "trajectory.csv" in names
    for name in names:
        if name.endswith(".csv") or name == "summary.json":
            assert (tmp_path / "out" / name).read_bytes() == (plan_outs[config] / name).read_bytes(), name
    (tmp_path / "file").write_text("")
    with pytest.raises(lieplan.Error, match=r"^--out .*file"):
        lieplan.plan(config).write(tmp_path / "file")


def test_demo_write_is_the_cli_demo(tmp_path, demo_out):
    lieplan.demo().write(tmp_path / "d", report=False)
    for name in ["trajectory-lie-algebra.csv", "joints.csv", "summary.json"]:
        assert (tmp_path / "d" / name).read_bytes() == (demo_out / name).read_bytes(), name


def test_profile_equals_the_demo_columns(demo_out):
    p = lieplan.profile(1004.9, 100.0, 100.0, 0.001)
    assert (p.n, p.n_accel, p.n_cruise) == (11049, 1000, 9049)
    table = read_csv(demo_out / "trajectory-lie-algebra.csv")
    summary = json.loads((demo_out / "summary.json").read_text())
    q = lieplan.profile(summary["length_mm"], 100.0, 100.0, 0.001)
    assert_same_columns({"t": q.t, "s": q.s, "v": q.v, "l": q.l}, {k: table[k] for k in "tsvl"}, "profile")


def test_profile_refusals():
    with pytest.raises(lieplan.Error, match=r"^max_velocity_mm_s must be a finite number > 0, got -1$"):
        lieplan.profile(10.0, -1.0, 100.0, 0.001)
    with pytest.raises(lieplan.Error, match=r"^max_jerk_mm_s3 must be a finite number > 0, got -5$"):
        lieplan.profile(10.0, 100.0, 100.0, 0.001, max_jerk_mm_s3=-5.0)


def test_an_s_curve_keeps_its_limits_on_the_ticks():
    # the demo path with a 1000 mm/s³ jerk: ramps of 0.1 s (docs/profile.md)
    p = lieplan.profile(1004.9, 100.0, 100.0, 0.001, max_jerk_mm_s3=1000.0)
    assert (p.n, p.n_accel, p.n_cruise) == (11149, 1100, 8949)
    assert p.s[-1] == 1004.9 and p.l[-1] == 1.0
    speed = np.concatenate([[0.0], np.diff(p.s) / 0.001, [0.0, 0.0]])
    acc = np.diff(speed) / 0.001
    jerk = np.diff(acc) / 0.001
    # round-off of S ≈ 1000 mm differenced three times over T = 1 ms: 8ε·1005/T³ ≈ 1.8e-3
    assert np.abs(jerk).max() <= 1000.0 + 2e-3
    assert np.abs(acc).max() <= 100.0 + 1e-6


def test_a_panic_is_an_exception_not_an_abort():
    with pytest.raises(lieplan.Error, match="internal error in lieplan"):
        lieplan._native._panic_for_tests()


def test_help_tells_the_keys():
    doc = lieplan.plan.__doc__
    for key in ["period_s", "max_velocity_mm_s", "points", "fit", "method", "compare", "euler_xyz_deg", "[robot]"]:
        assert key in doc, key
    assert "standoff_mm" in lieplan.scan.__doc__
