"""The two-axle vehicle's outputs as pandas and numpy read them (docs/model.md §10): the rows
per axle, the seat's figures against each other, the verdict recomputed from the table, and
the modes in frequency.parquet against an eigen-solve written here from the scenario's
figures (numpy, not suspviz's own code)."""

import json
import tomllib

import numpy as np
import pandas as pd
import pytest

from conftest import ROOT, report_json, run_scenario

SCENARIO = ROOT / "scenarios" / "truck_two_axle_design.toml"


@pytest.fixture(scope="module")
def truck(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("truck_two_axle")
    return run_scenario(tmp, SCENARIO.read_text())


def test_one_row_per_speed_seed_and_axle(truck):
    d = pd.read_parquet(truck / "indexes.parquet")
    s = tomllib.loads(SCENARIO.read_text())
    speeds, seeds = s["run"]["speeds_kmh"], s["run"].get("seeds", [1])
    assert len(d) == len(speeds) * len(seeds) * 2
    assert set(d.axle) == {"front", "rear"}
    for axle in ("front", "rear"):
        a = d[d.axle == axle]
        assert len(a) == len(speeds) * len(seeds)
        # The corner's design columns are that axle's.
        assert (a.stiffness_n_per_mm == s["design"][axle]["stiffness_n_per_mm"]).all()
        assert a[[f"index{i}" for i in range(1, 8)]].notna().all().all()
    # The vehicle's columns are the same on both axles' rows of a cell.
    f, r = d[d.axle == "front"].reset_index(), d[d.axle == "rear"].reset_index()
    for c in ("rms_pitch_acceleration_full_rad_s2", "seat_weighted_rms_full_m_s2", "feasible"):
        assert (f[c] == r[c]).all(), c
    # The rear body is lighter when empty: it shakes more there than above the front axle.
    assert (r.index1 > f.index1).all()
    # A design alone is its own start point: its objective is 1, as a quarter car's [design]
    # rows have it, from the seat's a_w and both axles' Index3 against themselves.
    assert (d.objective == 1.0).all() and d.start.all() and d.chosen.all()


def test_seat_figures_agree_with_each_other(truck):
    d = pd.read_parquet(truck / "indexes.parquet")
    for load in ("empty", "full"):
        seat = d[f"seat_weighted_rms_{load}_m_s2"]
        floor = d[f"floor_weighted_rms_{load}_m_s2"]
        np.testing.assert_allclose(d[f"seat_effective_amplitude_{load}_pct"], 100 * seat / floor, rtol=1e-12)
        assert (d[f"seat_travel_peak_{load}_mm"] >= d[f"seat_travel_rms_{load}_mm"]).all()
        assert (d[f"seat_crest_factor_{load}"] >= 1.0).all()
        # The seat isolates the driver from the floor's vibration on these roads.
        assert (seat < floor).all()


def test_the_verdict_is_the_limits_recomputed_from_the_table(truck):
    d = pd.read_parquet(truck / "indexes.parquet")
    s = tomllib.loads(SCENARIO.read_text())
    cap = s["limits"]["seat_weighted_rms_m_s2"]
    travel = d.axle.map({a: s["axle"][a]["travel_mm"] for a in ("front", "rear")}).astype(float)
    row_ok = (d.index4 < 0) & (d.index5 > -travel)
    row_ok &= (d.seat_weighted_rms_empty_m_s2 < cap) & (d.seat_weighted_rms_full_m_s2 < cap)
    # A cell (speed, seed) is feasible when both of its axles' rows meet every limit.
    cell_ok = row_ok.groupby([d.speed_kmh, d.seed]).transform("all")
    ok = cell_ok
    assert (d.feasible == ok).all()
    rep = report_json(truck)
    assert rep["feasible"] == bool(d.feasible.all())
    assert rep["layout"] == "two_axle"
    # The report names the binding limit with its axle, e.g. "Index4 < 0 (tops out, rear, empty)".
    assert any(a in rep["binding"]["limit"] for a in ("front", "rear", "seat"))


def _pitch_plane(s: dict, load: str):
    """M, C, K of [z, θ, z_uf, z_ur, z_s] from the scenario's own figures (numpy, not
    suspviz's code), the dampers at their mean coefficient; with the levers: (M, C, K, a,
    x_b, x_s)."""
    L = s["vehicle"]["wheelbase_m"]
    fr, rr, seat = s["axle"]["front"], s["axle"]["rear"], s["seat"]
    d = {a: s["design"][a] for a in ("front", "rear")}
    v = s["vehicle"][load]
    mf = v["front_axle_load_kg"] - 2 * fr["unsprung_mass_kg"]
    mr = v["rear_axle_load_kg"] - 2 * rr["unsprung_mass_kg"]
    m = mf + mr
    a = L * mr / m
    i_total = m * v["pitch_radius_of_gyration_m"] ** 2
    ms, xs = seat["mass_kg"], seat["x_from_front_axle_m"]
    mb = m - ms
    xb = (m * a - ms * xs) / mb
    ib = i_total - mb * (xb - a) ** 2 - ms * (xs - a) ** 2
    M = np.diag([mb, ib, 2 * fr["unsprung_mass_kg"], 2 * rr["unsprung_mass_kg"], ms])
    K = np.zeros((5, 5))
    C = np.zeros((5, 5))

    def element(e, k, c):
        e = np.array(e, float)
        K[:] += k * np.outer(e, e)
        C[:] += c * np.outer(e, e)

    for axle, x, col in (("front", 0.0, 2), ("rear", L, 3)):
        e = [1.0, xb - x, 0, 0, 0]
        e[col] = -1.0
        k = d[axle]["stiffness_n_per_mm"] * 1e3
        c = 0.5 * (d[axle]["tension_damping_ns_per_mm"] + d[axle]["compression_damping_ns_per_mm"]) * 1e3
        element(e, 2 * k, 2 * c)
        t = fr if axle == "front" else rr
        e = [0, 0, 0, 0, 0]
        e[col] = 1.0
        element(e, 2 * t["tire_stiffness_n_per_mm"] * 1e3, 2 * t.get("tire_damping_ns_per_mm", 0.0) * 1e3)
    element([-1.0, -(xb - xs), 0, 0, 1.0], seat["stiffness_n_per_mm"] * 1e3, seat["damping_ns_per_mm"] * 1e3)
    return M, C, K, a, xb, xs


def test_modes_agree_with_an_eigen_solve_written_here(truck):
    s = tomllib.loads(SCENARIO.read_text())
    f = pd.read_parquet(truck / "frequency.parquet")
    L = s["vehicle"]["wheelbase_m"]
    for load in ("empty", "full"):
        v = s["vehicle"][load]
        M, C, K, a, _, _ = _pitch_plane(s, load)
        Minv = np.linalg.inv(M)
        A = np.block([[np.zeros((5, 5)), np.eye(5)], [-Minv @ K, -Minv @ C]])
        lam = np.linalg.eigvals(A)
        mine = np.sort(np.abs(lam[lam.imag > 0]) / (2 * np.pi))
        theirs = np.sort(f[f.load == load].frequency_hz.to_numpy())
        assert len(theirs) == 5 and set(f[f.load == load]["mode"]) == {"bounce", "pitch", "front_wheel_hop", "rear_wheel_hop", "seat"}
        np.testing.assert_allclose(theirs, mine, rtol=1e-9)
        row = f[f.load == load].iloc[0]
        assert row.dynamic_index == pytest.approx(v["pitch_radius_of_gyration_m"] ** 2 / (a * (L - a)), rel=1e-12)
        assert row.cg_from_front_axle_m == pytest.approx(a, rel=1e-12)
    # Olley: the rear's partial frequency above the front's, at full load.
    full = f[f.load == "full"].iloc[0]
    assert full.frequency_ratio > 1.0


def test_report_formats_say_the_same(truck, tmp_path):
    import subprocess
    from conftest import suspviz

    text = subprocess.run([suspviz(), "report", str(truck)], check=True, capture_output=True, text=True).stdout
    md = subprocess.run([suspviz(), "report", str(truck), "--format", "markdown"], check=True, capture_output=True, text=True).stdout
    j = report_json(truck)
    for s in (text, md):
        assert "two-axle vehicle" in s and "Modes (labelled by eigenvector)" in s
        assert j["binding"]["limit"] in s
    # The HTML page is the run's, with the vehicle's table, the modes, each axle and the seat.
    page = tmp_path / "report.html"
    subprocess.run([suspviz(), "report", str(truck), "--format", "html", "-o", str(page)], check=True)
    html = page.read_text()
    assert html == (truck / "report.html").read_text()
    for heading in ("The vehicle", "Modes", "Each axle's indexes", "The driver's seat"):
        assert f">{heading}<" in html, heading
    assert html.count("<svg") == 3  # the transmissibility, the indexes, the seat
    import html as h

    assert h.escape(j["binding"]["limit"], quote=False) in html
    for f in j["loads"]:
        assert f"{f['body']['sprung_mass_kg']:.0f}" in html
        assert f"{f['dynamic_index']:.3f}" in html


def test_timeseries_per_axle(truck):
    """timeseries.parquet as pandas reads it: each axle's rows under the quarter car's names,
    the rear wheel's road the front's L/v later, and the body moving as one rigid body."""
    ts = pd.read_parquet(truck / "timeseries.parquet")
    s = tomllib.loads(SCENARIO.read_text())
    speeds, seeds = s["run"]["speeds_kmh"], s["run"].get("seeds", [1])
    wheelbase = s["vehicle"]["wheelbase_m"]
    x_seat = s["seat"]["x_from_front_axle_m"]
    dt = s["run"].get("dt_s", 0.001)
    decimate = 10  # the default
    samples = round(sum(g["duration_s"] for g in s["road"]["segments"]) / dt) // decimate
    assert len(ts) == len(speeds) * len(seeds) * 2 * 2 * samples
    quarter = ["road_mm", "sprung_displacement_mm", "unsprung_displacement_mm", "sprung_acceleration_m_s2",
               "suspension_deformation_mm", "tire_load_coefficient"]
    vehicle = ["pitch_mrad", "pitch_acceleration_rad_s2", "seat_displacement_mm", "seat_acceleration_m_s2",
               "seat_floor_acceleration_m_s2", "seat_travel_mm"]
    assert ts[quarter + vehicle].notna().all().all()
    # The paper's linear corners: no element forces.
    assert ts[["bump_stop_force_n", "rebound_stop_force_n", "tire_force_n"]].isna().all().all()
    idx = pd.read_parquet(truck / "indexes.parquet")
    checked_delay = 0
    for (v, seed, load), g in ts.groupby(["speed_kmh", "seed", "load"], observed=True):
        f = g[g.axle == "front"].sort_values("t_s").reset_index(drop=True)
        r = g[g.axle == "rear"].sort_values("t_s").reset_index(drop=True)
        assert len(f) == len(r) == samples
        assert (f.t_s.values == r.t_s.values).all()
        # The rear road is the front road L/v later, sample for sample where L/v is a whole
        # number of samples, and flat before the rear wheel reaches the road's start.
        delay = wheelbase / (v / 3.6)
        lag = delay / (dt * decimate)
        if abs(lag - round(lag)) < 1e-9:
            n = round(lag)
            np.testing.assert_array_equal(r.road_mm.values[n:], f.road_mm.values[:-n])
            assert (r.road_mm.values[: n - 1] == 0.0).all()
            checked_delay += 1
        # One rigid body: pitch from the two body points, the floor under the seat between them.
        np.testing.assert_allclose(
            f.pitch_mrad, (f.sprung_displacement_mm - r.sprung_displacement_mm) / wheelbase, rtol=1e-9, atol=1e-12)
        af, ar = f.sprung_acceleration_m_s2.values, r.sprung_acceleration_m_s2.values
        np.testing.assert_allclose(f.pitch_acceleration_rad_s2, (af - ar) / wheelbase, rtol=1e-7, atol=1e-9)
        np.testing.assert_allclose(
            f.seat_floor_acceleration_m_s2, af + x_seat / wheelbase * (ar - af), rtol=1e-7, atol=1e-9)
        # The vehicle's columns are the same on both axles' rows.
        for c in vehicle:
            assert (f[c].values == r[c].values).all(), c
        # The decimated samples give the table's RMS figures (every step) to within a percent.
        for axle, a in (("front", f), ("rear", r)):
            row = idx[(idx.speed_kmh == v) & (idx.seed == seed) & (idx.axle == axle)].iloc[0]
            index = row.index1 if load == "empty" else row.index2
            rms = np.sqrt(np.mean(a.sprung_acceleration_m_s2.values ** 2))
            assert rms == pytest.approx(index, rel=0.01), (v, seed, load, axle)
        travel = np.sqrt(np.mean(f.seat_travel_mm.values ** 2))
        assert travel == pytest.approx(row[f"seat_travel_rms_{load}_mm"], rel=0.01)
    assert checked_delay >= 3 * len(seeds) * 2


def test_the_html_page_renders_in_chromium(truck, tmp_path):
    """The two-axle page in headless Chromium: no console messages, its figures drawn."""
    from PIL import Image

    from test_html import WINDOW, browse, console_messages

    page = truck / "report.html"
    p = browse(page, "--dump-dom")
    assert console_messages(p.stderr) == [], console_messages(p.stderr)
    assert "Two-axle vehicle report" in p.stdout
    shot = tmp_path / "two_axle.png"
    browse(page, f"--screenshot={shot}")
    im = Image.open(shot).convert("RGB")
    assert im.size == tuple(int(v) for v in WINDOW.split(","))
    data = im.resize((im.width // 2, im.height // 2)).tobytes()
    pixels = [tuple(data[i : i + 3]) for i in range(0, len(data), 3)]
    assert sum(1 for q in pixels if sum(q) < 720) / len(pixels) > 0.05


def _chunks(path):
    from test_rrd import chunks

    return chunks(path)


def test_recordings_verify_and_hold_the_tables(truck):
    """indexes.rrd and timeseries.rrd as rerun-sdk reads them: `rerun rrd verify` passes, the
    scenario is a property, each axle's Index curves are the table's values."""
    import subprocess

    from test_rrd import rerun_cli

    for name in ("indexes.rrd", "timeseries.rrd"):
        f = truck / name
        r = subprocess.run([rerun_cli(), "rrd", "verify", str(f)], capture_output=True, text=True)
        assert r.returncode == 0, f"{name}: {r.stdout}\n{r.stderr}"
    c = _chunks(truck / "indexes.rrd")
    props = c["/__properties/scenario"][0][1]
    assert props.column("toml").to_pylist()[0][0] == SCENARIO.read_text()
    d = pd.read_parquet(truck / "indexes.parquet")
    s = tomllib.loads(SCENARIO.read_text())
    speeds, seeds = s["run"]["speeds_kmh"], s["run"].get("seeds", [1])
    for axle in ("front", "rear"):
        for i in range(1, 8):
            rows = [rb for static, rb in c[f"/{axle}/index{i}/speeds"] if not static]
            values = [v for rb in rows for v in rb.column("Scalars:scalars").to_pylist()]
            assert len(values) == len(speeds)
            for v, vals in zip(speeds, values):
                want = d[(d.axle == axle) & (d.speed_kmh == v)].sort_values("seed")[f"index{i}"].tolist()
                assert vals == pytest.approx(want, rel=1e-12), (axle, i, v)
        limit = [rb for static, rb in c[f"/{axle}/index5/limit"] if not static]
        assert limit[0].column("Scalars:scalars").to_pylist()[0][0] == -s["axle"][axle]["travel_mm"]
    rows = [rb for static, rb in c["/vehicle/seat/speeds"] if not static]
    seat = [v for rb in rows for v in rb.column("Scalars:scalars").to_pylist()]
    for v, vals in zip(speeds, seat):
        cell = d[(d.axle == "front") & (d.speed_kmh == v)].sort_values("seed")
        want = cell.seat_weighted_rms_empty_m_s2.tolist() + cell.seat_weighted_rms_full_m_s2.tolist()
        assert vals == pytest.approx(want, rel=1e-12)


def test_side_view_draws_the_simulated_motion(truck):
    """The side view's wheels and seat are the time series drawn: each frame's wheel height is
    the wheel's radius plus its displacement times the stated exaggeration, the front wheel
    ahead of the rear by the wheelbase."""
    import re

    from test_rrd import frame_rows

    c = _chunks(truck / "timeseries.rrd")
    ts = pd.read_parquet(truck / "timeseries.parquet")
    s = tomllib.loads(SCENARIO.read_text())
    wheelbase = s["vehicle"]["wheelbase_m"]
    v = max(s["run"]["speeds_kmh"])
    seed = s["run"]["seeds"][0]
    tag = f"{v:g}kmh_seed{seed}" if len(s["run"]["seeds"]) > 1 else f"{v:g}kmh"
    info = next(rb for static, rb in c[f"/side_info/{tag}"] if static)
    scale = float(re.search(r"×([0-9.]+)", info.column("TextDocument:text").to_pylist()[0][0]).group(1))
    checked = 0
    for load in ("empty", "full"):
        frames = frame_rows(c, f"/side/{tag}/{load}/wheels", "Points2D:positions")
        assert len(frames) > 100
        run = ts[(ts.speed_kmh == v) & (ts.seed == seed) & (ts.load == load)]
        for axle, k in (("front", 0), ("rear", 1)):
            a = run[run.axle == axle].set_index("t_s")
            for t_ns, pos in frames[1::97]:
                t = round(t_ns / 1e9, 6)
                zu = a.loc[a.index[abs(a.index - t) < 1e-9][0], "unsprung_displacement_mm"] / 1e3
                x, y = pos[k]
                assert y == pytest.approx(-(0.5 + zu * scale), abs=1e-5), (load, axle, t)
                assert x == pytest.approx(wheelbase / 2 if axle == "front" else -wheelbase / 2, abs=1e-6)
                checked += 1
    assert checked > 20


@pytest.fixture(scope="module")
def truck_with_stops(tmp_path_factory):
    """The truck at 40 km/h on a shorter road, with a bump stop and a rebound stop on the rear
    axle only: the rear's full load reaches the one, its empty corner the other."""
    text = SCENARIO.read_text()
    text = text.replace("speeds_kmh = [10.0, 20.0, 30.0, 40.0]", "speeds_kmh = [40.0]")
    text = text.replace("seeds = [1, 2, 3]", "seeds = [1]").replace("duration_s = 30.0", "duration_s = 10.0")
    text += """
[axle.rear.bump_stop]
clearance_mm = 90.0
force_n = [[0.0, 0.0], [10.0, 4000.0], [20.0, 15000.0], [30.0, 45000.0]]

[axle.rear.rebound_stop]
clearance_mm = 4.0
force_n = [[0.0, 0.0], [5.0, 5000.0], [10.0, 30000.0]]
"""
    return run_scenario(tmp_path_factory.mktemp("truck_stops"), text)


def test_side_view_stops_are_red_exactly_where_they_act(truck_with_stops):
    """The rear's bump stop is red in exactly the frames where timeseries.parquet has its force
    > 0, and so is its rebound strap; the front, without stops, draws none."""
    from test_rrd import frame_rows

    folder = truck_with_stops
    c = _chunks(folder / "timeseries.rrd")
    ts = pd.read_parquet(folder / "timeseries.parquet")
    assert ts[ts.axle == "front"].bump_stop_force_n.isna().all()
    red = [230, 40, 40, 255]
    acted = {}
    for load in ("empty", "full"):
        rear = ts[(ts.axle == "rear") & (ts.load == load)].set_index("t_s")
        for entity, column in (("bump_stops", "bump_stop_force_n"), ("rebound_stops", "rebound_stop_force_n")):
            frames = frame_rows(c, f"/side/40kmh/{load}/{entity}", f"{'Boxes2D' if entity == 'bump_stops' else 'LineStrips2D'}:colors")
            assert len(frames) > 100
            n_red = 0
            for t_ns, colors in frames[1:]:
                # One rear stop per frame; colours are packed RGBA.
                (rgba,) = colors
                is_red = [(rgba >> s) & 0xFF for s in (24, 16, 8, 0)] == red
                t = t_ns / 1e9
                force = rear.loc[rear.index[abs(rear.index - t) < 1e-9][0], column]
                assert is_red == (force > 0.0), (load, entity, t, force)
                n_red += is_red
            acted[(load, entity)] = n_red
    assert acted[("full", "bump_stops")] > 0 and acted[("empty", "rebound_stops")] > 0, acted
    assert "/side/40kmh/full/strikers" in c


def test_a_profile_roads_file_is_kept_with_the_two_axle_recording(tmp_path):
    """On a profile road the two-axle recording keeps the file it drove, byte for byte, under
    the name the quarter car's recording gives it, and its tables record the file's SHA-256."""
    import hashlib
    import re
    import shutil

    import pyarrow.parquet as pq

    from conftest import ROOT

    shutil.copy(ROOT / "scenarios" / "roads" / "haul_road.csv", tmp_path / "haul.csv")
    text = (ROOT / "scenarios" / "truck_two_axle_design.toml").read_text()
    road = text.index("[road]")
    text = text[:road] + '[road]\nkind = "profile"\nfile = "haul.csv"\n\n' + text[text.index("[run]"):]
    text = re.sub(r"(?m)^speeds_kmh = .*$", "speeds_kmh = [30.0]", text)
    text = re.sub(r"(?m)^seeds = .*$", "seeds = [1]", text)
    folder = run_scenario(tmp_path, text, "--timeseries", "none")
    copy = folder / "road_profile.csv"
    assert copy.read_bytes() == (tmp_path / "haul.csv").read_bytes()
    meta = pq.read_metadata(folder / "indexes.parquet").metadata
    assert meta[b"suspviz.road.sha256"].decode() == hashlib.sha256(copy.read_bytes()).hexdigest()


def _section(text: str, name: str) -> str:
    """The `[name]` section of a scenario's text, up to the next section."""
    out, inside = [], False
    for line in text.splitlines():
        if line.startswith("["):
            inside = line.split("#")[0].strip() == f"[{name}]"
        if inside:
            out.append(line)
    return "\n".join(out) + "\n"


def test_road_describes_the_road_both_axles_drive(tmp_path):
    """`suspviz road` on the two-axle truck describes the very road a quarter car with its
    [road] and [run] describes (the same realisation, IRI and class), and says when the rear
    wheel meets it."""
    import subprocess

    from conftest import CORNER, suspviz

    text = SCENARIO.read_text()
    quarter = tmp_path / "quarter.toml"
    quarter.write_text(
        'name = "truck_road"\n' + CORNER + _section(text, "road") + _section(text, "run")
        + "[design]\nstiffness_n_per_mm = 260.0\ntension_damping_ns_per_mm = 16.0\ncompression_damping_ns_per_mm = 8.0\n"
    )
    def road(path):
        p = subprocess.run([suspviz(), "road", str(path), "--format", "json"], capture_output=True, text=True)
        assert p.returncode == 0, p.stderr
        return json.loads(p.stdout)

    two, one = road(SCENARIO), road(quarter)
    notes = [n for n in two.pop("notes") if "rear wheel" in n]
    one.pop("notes")
    assert len(notes) == 1, notes
    s = tomllib.loads(text)
    wheelbase = s["vehicle"]["wheelbase_m"]
    for v in s["run"]["speeds_kmh"]:
        assert f"{wheelbase / (v / 3.6):.3f} s at {v:g} km/h" in notes[0], notes
    assert two.pop("road").replace(s["name"], "X") == one.pop("road").replace("truck_road", "X")
    assert two == one


def test_replay_verify_re_simulates_the_two_axle_rows(truck, tmp_path):
    """`replay --verify` on a two-axle recording simulates it again from its stored scenario
    and finds every row of indexes.parquet the same; a value changed in a copy is named."""
    import shutil
    import subprocess

    import pyarrow as pa
    import pyarrow.parquet as pq

    from conftest import suspviz

    p = subprocess.run([suspviz(), "replay", "--verify", str(truck)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    rows = len(pd.read_parquet(truck / "indexes.parquet"))
    assert f"verified: {rows} rows" in p.stdout, p.stdout
    edited = tmp_path / "edited"
    shutil.copytree(truck, edited)
    t = pq.read_table(edited / "indexes.parquet")
    i = t.column_names.index("index3")
    col = t.column(i).to_pylist()
    col[5] = col[5] * (1 + 1e-12)
    t = t.set_column(i, t.schema.field(i), pa.array(col, t.schema.field(i).type))
    pq.write_table(t, edited / "indexes.parquet")
    p = subprocess.run([suspviz(), "replay", "--verify", str(edited)], capture_output=True, text=True)
    assert p.returncode != 0
    assert "record 6" in p.stderr and "index3" in p.stderr, p.stderr
    assert f"1 of {rows} rows differ" in p.stderr, p.stderr


def test_the_rear_wheel_must_leave_the_last_pulse_before_the_run_ends(tmp_path):
    """On a single pulse the run must last until the rear wheel, a wheelbase behind, has left
    it: at 10 km/h a 0.5 m bump at 10 m is behind the front wheel at 3.8 s and behind the
    rear one at 5.4 s, so a 5 s run is refused, naming its duration."""
    from conftest import refused

    text = SCENARIO.read_text()
    pulse = (
        '[road]\nkind = "single_pulse"\nshape = "cosine"\nheight_mm = 60.0\nlength_m = 0.5\n'
        "start_m = 10.0\nduration_s = 5.0\n"
    )
    bad = text.replace(_section(text, "road"), pulse + "\n")
    bad = bad.replace(_section(bad, "run"), "[run]\nspeeds_kmh = [10.0]\ndt_s = 0.001\n\n")
    refused(tmp_path, bad, "duration_s = 5.0", ["road.duration_s", "10 km/h", "last pulse", "5.40 s"])


def test_transmissibility_agrees_with_a_frequency_response_written_here(truck):
    """transmissibility.parquet against (−ω²M + iωC + K) q = the tires' road forces, the rear
    road the front's e^(−iωL/v) (numpy from the scenario's figures): the seat, the body above
    each axle and each tire's load coefficient, at every speed and load; the wheelbase filter
    makes the speeds differ."""
    s = tomllib.loads(SCENARIO.read_text())
    t = pd.read_parquet(truck / "transmissibility.parquet")
    L = s["vehicle"]["wheelbase_m"]
    speeds = s["run"]["speeds_kmh"]
    fr, rr = s["axle"]["front"], s["axle"]["rear"]
    assert set(t.load) == {"empty", "full"} and sorted(set(t.speed_kmh)) == sorted(speeds)
    for load in ("empty", "full"):
        M, C, K, _, xb, xs = _pitch_plane(s, load)
        v = s["vehicle"][load]
        for speed in speeds:
            rows = t[(t.load == load) & (t.speed_kmh == speed)].sort_values("frequency_hz")
            assert len(rows) > 50
            for _, r in rows.iloc[::7].iterrows():
                w = 2 * np.pi * r.frequency_hz
                zr = np.array([1.0, np.exp(-1j * w * L / (speed / 3.6))])
                f = np.zeros(5, complex)
                kt = [2 * fr["tire_stiffness_n_per_mm"] * 1e3, 2 * rr["tire_stiffness_n_per_mm"] * 1e3]
                ct = [2 * fr.get("tire_damping_ns_per_mm", 0.0) * 1e3, 2 * rr.get("tire_damping_ns_per_mm", 0.0) * 1e3]
                for i in range(2):
                    f[2 + i] = (kt[i] + 1j * w * ct[i]) * zr[i]
                q = np.linalg.solve(-w * w * M + 1j * w * C + K, f)
                at = lambda x: q[0] + q[1] * (xb - x)
                loads = [v["front_axle_load_kg"] * 9.81 / 2, v["rear_axle_load_kg"] * 9.81 / 2]
                want = {
                    "seat_acceleration_per_m": abs(w * w * q[4]),
                    "front_body_acceleration_per_m": abs(w * w * at(0.0)),
                    "rear_body_acceleration_per_m": abs(w * w * at(L)),
                    "floor_acceleration_per_m": abs(w * w * at(xs)),
                    "front_tire_load_coefficient_per_m": abs((q[2] - zr[0]) * kt[0] / 2 / loads[0]),
                    "rear_tire_load_coefficient_per_m": abs((q[3] - zr[1]) * kt[1] / 2 / loads[1]),
                }
                for c, x in want.items():
                    assert r[c] == pytest.approx(x, rel=1e-6), (load, speed, r.frequency_hz, c)
    # The wheelbase filter: at the frequency where the rear's road is the front's opposite
    # (ωL/v = π), the two speeds' body responses differ.
    a, b = (t[(t.load == "full") & (t.speed_kmh == v)].set_index("frequency_hz") for v in speeds[:2])
    assert (a.rear_body_acceleration_per_m - b.rear_body_acceleration_per_m).abs().max() > 0.1 * a.rear_body_acceleration_per_m.max()
