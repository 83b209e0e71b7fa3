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


@pytest.fixture(scope="session")
def pothole(tmp_path_factory) -> Path:
    """The shipped pothole scenario as it is, every step in the time series (--decimate 1)."""
    from conftest import ROOT, run_scenario

    return run_scenario(tmp_path_factory.mktemp("pothole"), (ROOT / "scenarios" / "pothole.toml").read_text(), "--decimate", "1")


def frame_rows(c, entity: str, column: str):
    """(time ns, value per car) of every frame of `entity`'s `column`, in time order."""
    rows = []
    for static, rb in c[entity]:
        if static or column not in rb.schema.names:
            continue
        rows.extend(zip(rb.column("time").cast("int64").to_pylist(), rb.column(column).to_pylist()))
    rows.sort(key=lambda r: r[0])
    return rows


def design_cars(df: pd.DataFrame, speed: float) -> list[pd.DataFrame]:
    """The design's runs at one speed in the order the replay draws them: empty, then full."""
    runs = df[(df["stage"] == "design") & (df["speed_kmh"] == speed)]
    return [runs[runs["load"] == load].set_index((runs[runs["load"] == load]["t_s"] * 1e9).round().astype("int64")) for load in ["empty", "full"]]


def test_pothole_stops_are_red_exactly_where_they_act(pothole):
    """Both stops of the replay turn red in exactly the frames where timeseries.parquet has
    their force > 0: the rebound stop as the corner tops out in the hole, the bump stop on its
    far edge."""
    c = chunks(pothole / "timeseries.rrd")
    df = pd.read_parquet(pothole / "timeseries.parquet")
    red = {"bump_stops": [0, 0], "rebound_stops": [0, 0]}
    for speed in sorted(df["speed_kmh"].unique()):
        cars = design_cars(df, speed)
        tag = f"{speed:g}kmh"
        for leaf, column, force in [
            ("bump_stops", "Boxes2D:colors", "bump_stop_force_n"),
            ("rebound_stops", "LineStrips2D:colors", "rebound_stop_force_n"),
        ]:
            rows = frame_rows(c, f"/replay/design/{tag}/{leaf}", column)
            assert len(rows) == 1 + round(4.0 / 0.04), (leaf, speed, len(rows))  # a frame every 40 ms, and the rest at 0
            for t, colors in rows:
                want = [STOP_CONTACT if t > 0 and car[force].loc[t] > 0 else STOP_FREE for car in cars]
                assert colors == want, (leaf, speed, t, colors, want)
                for k, col in enumerate(colors):
                    red[leaf][k] += col == STOP_CONTACT
    # The hole does what the scenario says: empty and full top out into the rebound stop, full
    # bottoms on the bump stop, each seen red in some frame.
    assert red["rebound_stops"][0] > 0 and red["rebound_stops"][1] > 0, red
    assert red["bump_stops"][1] > 0, red


def test_pothole_contact_times_are_the_time_series_counts(pothole):
    """indexes.parquet's contact times and time off the ground are dt times the number of
    steps whose time-series force says so (every step is in the time series here)."""
    ix = pd.read_parquet(pothole / "indexes.parquet")
    df = pd.read_parquet(pothole / "timeseries.parquet")
    dt = 0.001
    rebound = 0.0
    for _, row in ix.iterrows():
        for load in ["empty", "full"]:
            run = df[(df["stage"] == row["stage"]) & (df["point"] == row["point"]) & (df["speed_kmh"] == row["speed_kmh"]) & (df["load"] == load)]
            assert len(run) == 4000, (row["speed_kmh"], load, len(run))
            for col, n in [
                (f"rebound_stop_contact_{load}_s", int((run["rebound_stop_force_n"] > 0).sum())),
                (f"bump_stop_contact_{load}_s", int((run["bump_stop_force_n"] > 0).sum())),
                (f"time_off_ground_{load}_s", int((run["tire_force_n"] <= 0).sum())),
            ]:
                assert row[col] == pytest.approx(n * dt, rel=1e-12, abs=1e-15), (col, row["speed_kmh"], row[col], n)
            assert row[f"peak_rebound_stop_force_{load}_n"] == pytest.approx(run["rebound_stop_force_n"].max(), rel=1e-12, abs=1e-9)
            rebound += row[f"rebound_stop_contact_{load}_s"]
    assert rebound > 0.02, "the pothole must top the corner out"


def replay_scale(c, stage: str, tag: str) -> float:
    """The replay's vertical exaggeration, as its text states it (`drawn **×N**`)."""
    import re

    text = c[f"/replay_info/{stage}/{tag}"][0][1].column("TextDocument:text").to_pylist()[0][0]
    return float(re.search(r"\*\*×([0-9.]+)\*\*", text).group(1))


def wheel_clearances(folder: Path, stage: str, speed: float, cars: list[pd.DataFrame]):
    """Per frame and car (t > 0): (drawn clearance of the wheel's bottom above the road line, m
    in the drawing, y up; the car's time-series row). The road line's height under the wheel
    is interpolated on the logged road strip, moved by the frame's translation."""
    import numpy as np

    c = chunks(folder / "timeseries.rrd")
    base = f"/replay/{stage}/{speed:g}kmh"
    strips = next(rb for static, rb in c[f"{base}/road"] if static).column("LineStrips2D:strips").to_pylist()[0]
    assert len(strips) == len(cars)
    positions = dict(frame_rows(c, f"{base}/wheels", "Points2D:positions"))
    radii = dict(frame_rows(c, f"{base}/wheels", "Points2D:radii"))
    moves = dict(frame_rows(c, f"{base}/road", "Transform3D:translation"))
    assert positions.keys() == radii.keys() == moves.keys() and len(positions) > 50
    out = []
    for t in sorted(positions):
        if t == 0:
            continue
        tx, ty = moves[t][0][0], moves[t][0][1]
        for k, car in enumerate(cars):
            xs, ys = np.array([p[0] for p in strips[k]]), np.array([p[1] for p in strips[k]])
            road_y = float(np.interp(0.0 - tx, xs, ys)) + ty  # y down
            (px, py), r = positions[t][k], radii[t][k]
            assert px == 0.0
            out.append((road_y - (py + r), car.loc[t]))
    return out


def check_wheel_geometry(folder: Path, stage: str, speed: float, cars: list[pd.DataFrame], loads: list[str]):
    """On the ground the drawn wheel touches the road line (its radius grows as it unloads) or
    overlaps it by the dynamic tire deflection; off the ground (tire force 0) it is above the
    line by the wheel's height above the road beyond the tire's static deflection (its free
    radius), never below it. Returns the number of airborne frames drawn clearly above."""
    import tomllib

    sc = tomllib.loads((folder / "scenario.toml").read_text())
    v = sc["vehicle"]
    free = {
        load: (v[f"sprung_mass_{load}_kg"] + v["unsprung_mass_kg"]) * 9.81 / (v["tire_stiffness_n_per_mm"] * 1e3) for load in ["empty", "full"]
    }
    scale = replay_scale(chunks(folder / "timeseries.rrd"), stage, f"{speed:g}kmh")
    tol = 2e-4  # m in the drawing: float32 coordinates and the road line's chords (at least 2 cm apart)
    clearly = 0
    n = 0
    for gap, row in wheel_clearances(folder, stage, speed, cars):
        load = row["load"]
        above = (row["unsprung_displacement_mm"] - row["road_mm"]) / 1e3
        if row["tire_force_n"] > 0:
            assert gap <= tol, (stage, speed, load, row["t_s"], gap)
            assert gap == pytest.approx(min(0.0, above) * scale, abs=tol), (stage, speed, load, row["t_s"], gap, above)
        else:
            assert gap >= -tol, ("airborne wheel drawn into the road", stage, speed, load, row["t_s"], gap)
            assert gap == pytest.approx(max(0.0, above - free[load]) * scale, abs=tol), (stage, speed, load, row["t_s"], gap, above)
            clearly += gap > 10 * tol
        n += 1
    assert n > 0
    return clearly


def test_pothole_wheel_flies_above_the_road_and_lands_on_it(pothole):
    df = pd.read_parquet(pothole / "timeseries.parquet")
    clearly = sum(check_wheel_geometry(pothole, "design", s, design_cars(df, s), ["empty", "full"]) for s in sorted(df["speed_kmh"].unique()))
    assert clearly > 0, "no frame shows the wheel visibly above the road"


def test_truck_limits_wheel_flies_above_the_road_and_lands_on_it(truck_limits):
    df = pd.read_parquet(truck_limits / "timeseries.parquet")
    clearly = 0
    for stage in ["stiffness", "damping", "ratio"]:
        runs = df[df["stage"] == stage]
        cars = {}
        for (load, role), g in runs.groupby(["load", "role"], observed=True):
            for s in SLOTS[role]:
                cars[2 * (load == "full") + s] = g.set_index((g["t_s"] * 1e9).round().astype("int64"))
        clearly += check_wheel_geometry(truck_limits, stage, 40.0, [cars[k] for k in sorted(cars)], [])
    assert clearly > 0, "no frame shows the wheel visibly above the road"
