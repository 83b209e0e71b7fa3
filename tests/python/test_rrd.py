"""The Rerun recordings as the real clients read them: rerun-sdk 0.36.3's RrdReader and
`rerun rrd verify`, against the Parquet tables and the report."""

import os
import subprocess
from collections import defaultdict
from pathlib import Path

import pandas as pd
import pytest
from rerun.experimental import RrdReader

from conftest import report_json

STAGE_TIMELINE = {"stiffness": "stiffness_N_per_mm", "damping": "damping_N_s_per_m"}


def rerun_cli() -> str:
    exe = os.environ.get("RERUN_CLI")
    assert exe and Path(exe).is_file(), "RERUN_CLI must point at the rerun executable of rerun-sdk"
    return exe


def chunks(path: Path):
    """entity path -> list of (is_static, record batch)."""
    out = defaultdict(list)
    for ch in RrdReader(str(path)).stream():
        out[ch.entity_path].append((ch.is_static, ch.to_record_batch()))
    return out


def rrd_files(folder: Path):
    files = sorted(folder.glob("*.rrd"))
    assert files, f"no .rrd in {folder}"
    return files


@pytest.mark.parametrize("which", ["c_grade", "two_seeds"])
def test_rrd_verify_passes(which, request):
    for f in rrd_files(request.getfixturevalue(which)):
        p = subprocess.run([rerun_cli(), "rrd", "verify", str(f)], capture_output=True, text=True)
        assert p.returncode == 0, f"{f.name}: {p.stdout}\n{p.stderr}"


@pytest.mark.parametrize("which", ["c_grade", "two_seeds"])
def test_recordings_have_the_properties(which, request):
    folder = request.getfixturevalue(which)
    text = (folder / "scenario.toml").read_text()
    rep = report_json(folder)
    for f in rrd_files(folder):
        recs = RrdReader(str(f)).recordings()
        assert recs and all(r.kind == "recording" for r in recs)
        c = chunks(f)
        assert "/__properties/scenario" in c, f"{f.name} lacks the scenario property"
        props = c["/__properties/scenario"][0][1]
        assert props.column("toml").to_pylist()[0][0] == text
        assert props.column("name").to_pylist()[0][0] == rep["scenario"]
        assert "/__properties/suspviz" in c
    sweeps = chunks(folder / "sweeps.rrd")
    assert "/__properties/design" in sweeps


@pytest.mark.parametrize("which", ["c_grade", "two_seeds"])
def test_sweep_curves_match_the_tables(which, request):
    folder = request.getfixturevalue(which)
    rep = report_json(folder)
    ix = pd.read_parquet(folder / "indexes.parquet")
    c = chunks(folder / "sweeps.rrd")
    speeds = sorted(ix["speed_kmh"].unique())
    seeds = sorted(ix["seed"].unique())
    for st in rep["stages"]:
        name = st["stage"]
        for i in range(1, 8):
            path = f"/{name}/index{i}/speeds"
            assert path in c, f"missing {path}"
            rows = [rb for static, rb in c[path] if not static]
            n = sum(rb.num_rows for rb in rows)
            assert n == len(st["grid"]), f"{path}: {n} rows for {len(st['grid'])} grid points"
            # One series per speed (and seed): values equal the table's, grid point by grid point.
            values = [v for rb in rows for v in rb.column("Scalars:scalars").to_pylist()]
            table = ix[ix["stage"] == name].sort_values(["point", "speed_kmh", "seed"])
            for p, vals in enumerate(values):
                want = table[table["point"] == p][f"index{i}"].tolist()
                assert len(vals) == len(speeds) * len(seeds) == len(want)
                assert sorted(vals) == pytest.approx(sorted(want), rel=1e-12), (path, p)
        if name in STAGE_TIMELINE:
            rb = next(rb for static, rb in c[f"/{name}/index1/speeds"] if not static)
            assert STAGE_TIMELINE[name] in rb.schema.names


def test_time_series_are_recorded(two_seeds):
    c = chunks(two_seeds / "timeseries.rrd")
    ts = [p for p in c if p.startswith("/timeseries/")]
    assert ts, sorted(c)[:20]
    df = pd.read_parquet(two_seeds / "timeseries.parquet")
    runs = df.groupby(["stage", "point", "speed_kmh", "seed", "load"], observed=True).size()
    samples = int(runs.iloc[0])
    deformation = [p for p in ts if "/deformation" in p]
    assert deformation, ts[:20]
    for p in deformation[:5]:
        n = sum(rb.num_rows for static, rb in c[p] if not static)
        assert n == samples, (p, n, samples)


@pytest.fixture(scope="session")
def truck_limits(tmp_path_factory) -> Path:
    """truck_limits on a short C-D road at 40 km/h: bump-stop contact at full load, lift-off empty."""
    import re

    from conftest import ROOT, run_scenario

    text = (ROOT / "scenarios" / "truck_limits.toml").read_text()
    text = re.sub(r"segments = \[.*?\n\]", 'segments = [{ grade = "C", duration_s = 3.0 }, { grade = "D", duration_s = 5.0 }]', text, flags=re.S)
    text = text.replace("speeds_kmh = [10.0, 20.0, 30.0, 40.0]", "speeds_kmh = [40.0]")
    return run_scenario(tmp_path_factory.mktemp("truck_limits"), text)


STOP_FREE, STOP_CONTACT = 0x82828AFF, 0xE62828FF
# The replay's cars: start then chosen, empty then full (a start+chosen run is both).
SLOTS = {"start": [0], "chosen": [1], "start+chosen": [0, 1]}


def test_replay_bump_stop_is_red_exactly_where_it_pushes(truck_limits):
    c = chunks(truck_limits / "timeseries.rrd")
    df = pd.read_parquet(truck_limits / "timeseries.parquet")
    red = 0
    for stage in ["stiffness", "damping", "ratio"]:
        runs = df[df["stage"] == stage]
        cars = {}
        for (load, role), g in runs.groupby(["load", "role"], observed=True):
            for s in SLOTS[role]:
                cars[2 * (load == "full") + s] = g.set_index((g["t_s"] * 1e9).round().astype("int64"))["bump_stop_force_n"]
        order = [cars[k] for k in sorted(cars)]
        assert len(order) == 4, (stage, sorted(cars))
        rows = [rb for static, rb in c[f"/replay/{stage}/40kmh/bump_stops"] if not static]
        assert rows, stage
        frames = 0
        for rb in rows:
            times = rb.column("time").cast("int64").to_pylist()
            for t, colors in zip(times, rb.column("Boxes2D:colors").to_pylist()):
                frames += 1
                want = [STOP_CONTACT if t > 0 and f.loc[t] > 0 else STOP_FREE for f in order]
                assert colors == want, (stage, t)
                red += colors.count(STOP_CONTACT)
        assert frames == 1 + round(8.0 / 0.04), (stage, frames)  # a frame every 40 ms, and the rest at 0
    assert red > 0, "the road must reach the bump stop"


@pytest.mark.parametrize("which", ["c_grade", "two_seeds"])
def test_paper_replay_has_no_stops(which, request):
    c = chunks(request.getfixturevalue(which) / "timeseries.rrd")
    assert not [p for p in c if p.endswith("_stops")]
