# Tests of the Python module `aqueous` against the `aqueous` executable on the tiny mesh:
# a small implant + lens ROM is trained once per session, then queries, batched queries,
# bad input and a full-order run are compared with `aqueous query` / `aqueous transport`.
#
# Needs AQUEOUS_EXE (the built executable) and the module on PYTHONPATH (CTest sets both).
# AQUEOUS_TEST_ROM=<rom.h5> reuses a ROM trained with the command in `rom_path` below.
import csv
import json
import math
import os
import pathlib
import subprocess
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import aqueous

N_TIMES = 41
TRAIN = ["train", "--preset", "tiny", "--quiet", "--set", f"transport.n_times={N_TIMES}",
         "--routes", "implant,lens", "--max-runs", "4", "--n-timescales", "3", "--n-angles", "4",
         "--implant-grid-step-deg", "5", "--implant-location-deg", "-30:30"]
TRAIN_INJECTION = ["train", "--preset", "tiny", "--quiet", "--set", f"transport.n_times={N_TIMES}",
                   "--routes", "injection", "--max-runs", "3", "--transient-boluses", "0", "--calibrate", "0"]
CSV_COLUMNS = ["t_s", "retention", "cv", "mean_ac_ng_ml", "q1", "q2", "q3", "q4",
               "error_estimate", "cv_error_estimate"]


@pytest.fixture(scope="session")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("aqueous")


@pytest.fixture(scope="session")
def cache(work):
    c = work / "cache"
    c.mkdir()
    return c


@pytest.fixture(scope="session")
def run_cli(cache):
    exe = os.environ.get("AQUEOUS_EXE")
    if not exe or not pathlib.Path(exe).is_file():
        pytest.fail("AQUEOUS_EXE must name the built aqueous executable")
    env = dict(os.environ, AQUEOUS_CACHE=str(cache))

    def run(*args):
        p = subprocess.run([exe, *map(str, args)], env=env, capture_output=True, text=True)
        assert p.returncode == 0, f"aqueous {' '.join(map(str, args))} failed:\n{p.stderr}"
        return p.stdout
    return run


@pytest.fixture(scope="session")
def rom_path(work, run_cli):
    given = os.environ.get("AQUEOUS_TEST_ROM")
    if given and pathlib.Path(given).is_file():
        return pathlib.Path(given)
    out = work / "rom.h5"
    run_cli(*TRAIN, "--out", out)
    return out


@pytest.fixture(scope="session")
def injection_rom_path(work, run_cli):
    out = work / "rom_injection.h5"
    run_cli(*TRAIN_INJECTION, "--out", out)
    return out


@pytest.fixture(scope="session")
def rom(rom_path):
    return aqueous.Rom(str(rom_path))


@pytest.fixture(scope="session")
def tiny():
    return aqueous.Scenario.load("paper", {"transport.n_times": N_TIMES}, preset="tiny")


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: [r[k] for r in rows] for k in rows[0]}


def same_as_csv(values, cells, name):
    """values printed as the CLI prints them (%.10g) are the CSV's cells; NaN matches nan."""
    assert len(values) == len(cells), name
    for k, (v, c) in enumerate(zip(values, cells)):
        if math.isnan(v):
            assert c.lstrip("-") == "nan", f"{name}[{k}]: {v} vs {c}"
        else:
            assert "%.10g" % v == c, f"{name}[{k}]: {v!r} vs {c}"
            assert v == pytest.approx(float(c), rel=1e-9, abs=1e-300), name


def columns_of(r, estimates=True):
    cols = {"t_s": r.t_s, "retention": r.retention, "cv": r.cv, "mean_ac_ng_ml": r.mean_ac_ng_ml,
            "cleared": r.cleared, "in_source": r.in_source, "t_star": r.t_star}
    for j in range(4):
        cols[f"q{j + 1}"] = r.quadrants[..., j]
    if estimates:
        cols["error_estimate"] = r.error_estimate
        cols["cv_error_estimate"] = r.cv_error_estimate
    return cols


def same_json(a, b, path="summary"):
    """Equal to 1e-12 relative; the JSON file's null is a NaN or an infinity in memory."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and set(a) == set(b), path
        for k in a:
            same_json(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), path
        for k, (x, y) in enumerate(zip(a, b)):
            same_json(x, y, f"{path}[{k}]")
    elif a is None or b is None:
        other = b if a is None else a
        assert other is None or (isinstance(other, float) and not math.isfinite(other)), path
    elif isinstance(a, (int, float)) and not isinstance(a, bool):
        if isinstance(a, float) and math.isnan(a):
            assert math.isnan(b), path
        else:
            assert a == pytest.approx(b, rel=1e-12, abs=0), path
    else:
        assert a == b, path


def test_info_and_routes(rom):
    assert sorted(rom.routes) == ["implant", "lens"]
    info = rom.info()
    assert isinstance(info, dict)
    assert json.loads(json.dumps(info, default=str)) is not None
    text = json.dumps(info)
    assert "implant" in text and "lens" in text


def same_as_cli_query(r, out):
    """A Python query result against `aqueous query --out out`: every metrics.csv column as
    the CLI prints it, the summary to 1e-12 but the solve time (positive in both).
    Returns the CLI's summary without solve_ms."""
    cli = read_csv(out / "metrics.csv")
    cols = columns_of(r)
    for name in CSV_COLUMNS:
        same_as_csv(cols[name], cli[name], name)
    summary = json.loads((out / "query.json").read_text())
    mine = dict(r.summary)
    assert mine.pop("solve_ms") > 0 and summary.pop("solve_ms") > 0
    same_json(mine, summary)
    return summary


def test_query_equals_cli(rom, rom_path, tiny, run_cli, work):
    out = work / "q"
    run_cli("query", "--rom", rom_path, "--preset", "tiny", "--set", f"transport.n_times={N_TIMES}",
            "--route", "implant", "--timescale-s", "5e6", "--location", "12.5", "--out", out)
    r = rom.query(route="implant", timescale_s=5e6, location=12.5, scenario=tiny)
    assert r.t_s.shape == (N_TIMES,) and r.quadrants.shape == (N_TIMES, 4)
    summary = same_as_cli_query(r, out)
    assert r.rank == summary["rank"] and r.solve_ms > 0
    assert np.isfinite(r.relative_field_error_estimate)
    assert np.all(np.isfinite(r.field_error_estimate))
    assert r.summary["error_estimate"]["relative_l2_field"] == r.relative_field_error_estimate


def test_injection_query_equals_cli(injection_rom_path, tiny, run_cli, work):
    rom = aqueous.Rom(injection_rom_path)
    assert rom.routes == ["injection"]
    point = (0.5, -0.3, 1.1)  # mm; formatted so that it parses to the doubles of the CLI's text
    out = work / "qi"
    run_cli("query", "--rom", injection_rom_path, "--preset", "tiny", "--set", f"transport.n_times={N_TIMES}",
            "--route", "injection", "--location", "0.5,-0.3,1.1", "--out", out)
    r = rom.query("injection", location=point, scenario=tiny)
    same_as_cli_query(r, out)
    # outputs only: the same outputs from the adjoint, no field estimate
    o = rom.query("injection", location=np.array(point), scenario=tiny, outputs_only=True)
    np.testing.assert_allclose(o.mean_ac_ng_ml, r.mean_ac_ng_ml, rtol=1e-12, atol=1e-300)
    assert math.isnan(o.relative_field_error_estimate)
    points = np.array([point, (1.0, 0.5, 1.0), (-0.8, 0.2, 1.2)])
    b = rom.query_many("injection", location=points, scenario=tiny, threads=2)
    assert b.retention.shape == (3, N_TIMES)
    for i, p in enumerate(points):
        s1 = rom.query("injection", location=tuple(p), scenario=tiny)
        np.testing.assert_array_equal(b.mean_ac_ng_ml[i], s1.mean_ac_ng_ml)
        np.testing.assert_array_equal(b.error_estimate[i], s1.error_estimate)
    with pytest.raises(ValueError, match="location"):
        rom.query_many("injection", location=[1.0, 2.0], scenario=tiny)
    with pytest.raises(ValueError, match="implant"):
        rom.query("implant", scenario=tiny)


def test_query_options(rom, tiny):
    full = rom.query("implant", 5e6, 12.5, tiny)
    bare = rom.query("implant", 5e6, 12.5, tiny, estimate=False)
    np.testing.assert_array_equal(bare.retention, full.retention)
    assert np.all(np.isnan(bare.error_estimate)) and math.isnan(bare.relative_field_error_estimate)
    outputs = rom.query("implant", 5e6, 12.5, tiny, outputs_only=True)
    np.testing.assert_allclose(outputs.mean_ac_ng_ml, full.mean_ac_ng_ml, rtol=1e-12)
    assert math.isnan(outputs.relative_field_error_estimate)
    default = rom.query("implant", scenario=tiny)  # the scenario's timescale and angle
    assert default.t_s.shape == (N_TIMES,)
    lens = rom.query("lens", scenario=tiny)
    assert np.all(lens.in_source[1:] < 1)


def test_query_many_equals_single(rom, tiny):
    angles = np.array([-25.0, -3.3, 0.0, 12.5, 28.0])
    scales = np.array([2e6, 5e6, 1e7, 3e6, 8e6])
    b = rom.query_many("implant", timescale_s=scales, location=angles, scenario=tiny, threads=2)
    assert b.retention.shape == (5, N_TIMES) and b.quadrants.shape == (5, N_TIMES, 4)
    assert b.solve_ms.shape == (5,) and b.threads == 2
    for i in range(5):
        r = rom.query("implant", float(scales[i]), float(angles[i]), tiny)
        for name, v in columns_of(r).items():
            np.testing.assert_array_equal(columns_of(b)[name][i], v, err_msg=name)
        np.testing.assert_array_equal(b.field_error_estimate[i], r.field_error_estimate)
        assert b.relative_field_error_estimate[i] == r.relative_field_error_estimate
    # a scalar broadcasts; one thread gives the same numbers
    one = rom.query_many("implant", timescale_s=5e6, location=angles, scenario=tiny, threads=1)
    assert one.retention.shape == (5, N_TIMES)
    np.testing.assert_array_equal(one.retention[3], rom.query("implant", 5e6, 12.5, tiny).retention)
    lens = rom.query_many("lens", timescale_s=[1e4, 2e4, 5e4], scenario=tiny)
    assert lens.retention.shape == (3, N_TIMES)


def test_python_threads_share_a_rom(rom, tiny):
    angles = np.linspace(-28.0, 28.0, 16)
    ref = rom.query_many("implant", timescale_s=4e6, location=angles, scenario=tiny, threads=1)
    with ThreadPoolExecutor(4) as pool:
        got = list(pool.map(lambda a: rom.query("implant", 4e6, float(a), tiny), angles))
    for i, r in enumerate(got):
        np.testing.assert_array_equal(r.mean_ac_ng_ml, ref.mean_ac_ng_ml[i])
    assert "QueryResult" in repr(got[0]) and "16 points" in repr(ref)


def test_bad_input(rom, tiny, tmp_path):
    with pytest.raises(ValueError, match="timescale_s"):
        rom.query("implant", timescale_s=1e12, location=0.0, scenario=tiny)
    with pytest.raises(ValueError, match="timescale_s"):
        rom.query_many("implant", timescale_s=[5e6, 1e12], location=0.0, scenario=tiny)
    with pytest.raises(ValueError, match="route"):
        rom.query("nowhere", scenario=tiny)
    with pytest.raises(ValueError, match="injection"):
        rom.query("injection", location=(0.0, 0.0, 1.0), scenario=tiny)
    with pytest.raises(TypeError, match="timescale_s"):
        rom.query("implant", timescale_s="5e6", scenario=tiny)
    with pytest.raises(TypeError, match="timescale_s"):
        rom.query_many("implant", timescale_s="5e6", scenario=tiny)
    with pytest.raises(TypeError, match="location"):
        rom.query("implant", location=object(), scenario=tiny)
    with pytest.raises(TypeError, match="scenario"):
        rom.query("implant", scenario=42)
    with pytest.raises(ValueError, match="location"):
        rom.query("implant", location=(1.0, 2.0), scenario=tiny)
    with pytest.raises(ValueError, match="different lengths"):
        rom.query_many("implant", timescale_s=[5e6, 6e6], location=[0.0, 1.0, 2.0], scenario=tiny)
    bad = tmp_path / "garbage.h5"
    bad.write_bytes(b"\x89HDF garbage, not a ROM" * 64)
    with pytest.raises(OSError, match="garbage.h5"):
        aqueous.Rom(str(bad))
    with pytest.raises(FileNotFoundError):
        aqueous.Rom(str(tmp_path / "missing.h5"))
    with pytest.raises(ValueError, match="unknown scenario key"):
        aqueous.Scenario.load("paper", {"drug.nonsense": 1})
    with pytest.raises(TypeError, match="drug.dose_ug"):
        aqueous.Scenario.load("paper", {"drug.dose_ug": [1, 2]})
    with pytest.raises(FileNotFoundError):
        aqueous.Scenario.load(str(tmp_path / "none.toml"))


def test_scenario_overrides_scale_dose(rom, tiny):
    half = aqueous.Scenario.load("paper", {"transport.n_times": N_TIMES, "drug.dose_ug": 5}, preset="tiny")
    assert half.dose_ug == pytest.approx(5.0) and tiny.dose_ug == pytest.approx(10.0)
    assert half.mesh_preset == "tiny"
    texts = aqueous.Scenario.load("paper", [f"transport.n_times={N_TIMES}", "drug.dose_ug=5"], preset="tiny")
    assert texts.overrides == half.overrides and texts.values == half.values
    a = rom.query("implant", 5e6, 12.5, tiny)
    b = rom.query("implant", 5e6, 12.5, half)
    np.testing.assert_allclose(b.retention, a.retention, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(b.mean_ac_ng_ml, 0.5 * a.mean_ac_ng_ml, rtol=1e-10, atol=1e-300)
    np.testing.assert_allclose(b.quadrants, 0.5 * a.quadrants, rtol=1e-10, atol=1e-300)


def test_run_transport_equals_cli(run_cli, cache, work):
    out = work / "t_cli"
    run_cli("transport", "--preset", "tiny", "--quiet", "--set", "transport.n_times=21", "--route", "lens",
            "--out", out)
    sc = aqueous.Scenario.load("paper", {"transport.n_times": 21}, preset="tiny")
    lines = []
    r = aqueous.run_transport(sc, "lens", out_dir=str(work / "t_py"), cache=str(cache), log=lines.append)
    assert r.t_s.shape == (21,) and r.quadrants.shape == (21, 4)
    assert (work / "t_py" / "metrics.csv").is_file()
    cli = read_csv(out / "metrics.csv")
    cols = columns_of(r, estimates=False)
    for name in ["t_s", "t_star", "retention", "cleared", "in_source", "mean_ac_ng_ml", "q1", "q2", "q3", "q4", "cv"]:
        same_as_csv(cols[name], cli[name], name)
    assert r.summary["n_dofs"] > 0
    assert all(isinstance(line, str) for line in lines)


def test_run_transport_log_error(cache, work):
    sc = aqueous.Scenario.load("paper", {"transport.n_times": 5}, preset="tiny")

    def log(line):
        raise ZeroDivisionError("from the log callback")
    with pytest.raises(ZeroDivisionError, match="log callback"):
        aqueous.run_transport(sc, "lens", out_dir=work / "t_log", cache=cache, log=log)
    with pytest.raises(TypeError, match="out_dir"):
        aqueous.run_transport(sc, "lens", cache=cache)
