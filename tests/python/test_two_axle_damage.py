"""[damage] on the two-axle vehicle (docs/model.md §11): each axle's corner counts its own
suspension and tire force, as the quarter car's does. Checked against the `rainflow` package
from PyPI on the forces the run recorded, against the initial selection's rows of the same
table, and for the bits it must not change."""

import json
import re
import subprocess

import numpy as np
import pandas as pd
import pytest
import rainflow

from conftest import ROOT, assert_exceedance_drawn, refused, run_scenario, suspviz

DESIGN = ROOT / "scenarios" / "truck_two_axle_design.toml"
MATCHING = ROOT / "scenarios" / "truck_two_axle.toml"
DAMAGE = "\n[damage]\nexponent = 5.0\n"
FORCES = [("suspension_force_n", "suspension_damage"), ("tire_force_n", "tire_damage")]
RATIOS = {
    "suspension_damage_ratio_empty": "suspension_damage_empty_per_km",
    "suspension_damage_ratio_full": "suspension_damage_full_per_km",
    "tire_damage_ratio_empty": "tire_damage_empty_per_km",
    "tire_damage_ratio_full": "tire_damage_full_per_km",
}


def short(path, segment_s, speeds="[20.0, 40.0]", seeds="[1]"):
    text = path.read_text()
    text = re.sub(r"duration_s = 30\.0", f"duration_s = {segment_s}", text)
    text = re.sub(r"(?m)^speeds_kmh = .*$", f"speeds_kmh = {speeds}", text)
    text = re.sub(r"(?m)^seeds = .*$", f"seeds = {seeds}", text)
    return re.sub(r"(?m)^(dt_s = .*)$", r"\1\nwarmup_s = 1.0", text, count=1)


def pseudo_damage(series, m=5.0):
    return sum(n * (rng / 1000.0) ** m for rng, _mean, n, _i, _j in rainflow.extract_cycles(list(series)))


@pytest.fixture(scope="module")
def design(tmp_path_factory):
    """The shipped two-axle design on an 8 s road, every step of every run recorded."""
    text = short(DESIGN, 2.0) + DAMAGE
    tmp = tmp_path_factory.mktemp("design")
    return run_scenario(tmp, text, "--timeseries", "all", "--decimate", "1"), text


def test_each_axle_counts_the_forces_it_recorded(design):
    """Each axle's damage per km, as the run counted it while it stepped, equals the PyPI
    package's count of that axle's forces recorded at --decimate 1 after the warm-up."""
    folder, _ = design
    ts = pd.read_parquet(folder / "timeseries.parquet")
    ix = pd.read_parquet(folder / "indexes.parquet")
    assert ts.suspension_force_n.notna().all() and ts.tire_force_n.notna().all()
    checked = 0
    for (axle, speed, load), run in ts[ts.t_s > 1.0 + 0.5e-3].groupby(["axle", "speed_kmh", "load"], observed=True):
        row = ix[(ix.axle == axle) & (ix.speed_kmh == speed)]
        assert len(row) == 1
        km = speed / 3.6 * (8.0 - 1.0) / 1000.0
        assert len(run) == 7000
        for signal, column in FORCES:
            want = pseudo_damage(run[signal]) / km
            assert want > 0
            assert row[f"{column}_{load}_per_km"].item() == pytest.approx(want, rel=1e-11), (axle, speed, load, signal)
            checked += 1
    assert checked == 2 * 2 * 2 * 2
    # The rear axle carries the payload: its suspension force's damage is the larger, full.
    full = ix.set_index(["axle", "speed_kmh"]).suspension_damage_full_per_km
    assert (full.loc["rear"] > full.loc["front"]).all()


def test_each_axles_spectra_are_the_binned_counts_of_its_forces(design):
    folder, _ = design
    ts = pd.read_parquet(folder / "timeseries.parquet")
    sp = pd.read_parquet(folder / "spectra.parquet")
    assert set(sp.axle) == {"front", "rear"} and set(sp.signal) == {"suspension_force", "tire_force"}
    checked = 0
    for (axle, speed, load), run in ts[ts.t_s > 1.0 + 0.5e-3].groupby(["axle", "speed_kmh", "load"], observed=True):
        km = speed / 3.6 * (8.0 - 1.0) / 1000.0
        for signal, column in [("suspension_force", "suspension_force_n"), ("tire_force", "tire_force_n")]:
            got = sp[(sp.axle == axle) & (sp.speed_kmh == speed) & (sp.load == load) & (sp.signal == signal)]
            got = got.sort_values("range_low_kn")
            want = {}
            for rng, count in rainflow.count_cycles(run[column].tolist()):
                b = int(np.floor(rng / 250.0))
                want[b] = want.get(b, 0.0) + count
            bins = np.rint(got.range_low_kn.to_numpy() / 0.25).astype(int)
            assert list(bins) == list(range(max(want) + 1)), (axle, speed, load, signal)
            assert got.cycles.tolist() == [want.get(b, 0.0) for b in bins], (axle, speed, load, signal)
            np.testing.assert_allclose(got.exceedance_per_km, got.cycles[::-1].cumsum()[::-1] / km, rtol=1e-12)
            checked += 1
    assert checked == 2 * 2 * 2 * 2


def test_damage_changes_no_other_two_axle_value(design, tmp_path):
    """Counting takes each axle's corner kernel (which writes the forces); every value the run
    computed without [damage] keeps its bits."""
    _, text = design
    plain = run_scenario(tmp_path, text.replace(DAMAGE, ""), "--timeseries", "all", "--decimate", "1")
    counted, _ = design
    for table in ["indexes", "timeseries", "frequency"]:
        a = pd.read_parquet(plain / f"{table}.parquet")
        b = pd.read_parquet(counted / f"{table}.parquet")
        assert len(a) == len(b)
        kept = [c for c in a.columns if a[c].notna().all()]
        assert len(kept) > 10
        pd.testing.assert_frame_equal(a[kept], b[kept], check_exact=True, obj=table)
    # The plain run has no damage: those columns are null.
    a = pd.read_parquet(plain / "indexes.parquet")
    assert a.suspension_damage_full_per_km.isna().all()
    assert not (plain / "spectra.parquet").exists()


def matching_text(cap=""):
    text = short(MATCHING, 6.0, seeds="[1, 2]")
    text = re.sub(r"(?m)^stiffness_coefficients = .*$", "stiffness_coefficients = [0.6, 0.8, 1.0, 1.2, 1.4]", text)
    text = re.sub(r"(?m)^damping_coefficients = .*$", "damping_coefficients = [0.6, 1.0, 1.4]", text)
    text = re.sub(r"(?m)^ratios = .*$", "ratios = [1.0, 2.0, 3.0]", text)
    if cap:
        text = text.replace("[limits]\n", f"[limits]\n{cap}\n")
    return text + DAMAGE


@pytest.fixture(scope="module")
def matched(tmp_path_factory):
    return run_scenario(tmp_path_factory.mktemp("free"), matching_text(), "--timeseries", "none")


def test_each_axles_damage_is_over_the_initial_selections_same_axle(matched):
    """Every row's ratio is its axle's damage per km over the same axle's at the initial
    selection (the first sweep's start point), same speed and seed, in every sweep."""
    ix = pd.read_parquet(matched / "indexes.parquet")
    first = ix[(ix.stage == "stiffness") & (ix.sweep_axle == "rear") & ix.start]
    reference = first.set_index(["axle", "speed_kmh", "seed"])
    assert len(reference) == 2 * 2 * 2
    keys = list(zip(ix.axle, ix.speed_kmh, ix.seed))
    for ratio, damage in RATIOS.items():
        assert ix[ratio].notna().all() and (ix[damage] > 0).all(), ratio
        want = ix[damage].to_numpy() / reference.loc[keys, damage].to_numpy()
        np.testing.assert_allclose(ix[ratio].to_numpy(), want, rtol=1e-15, atol=0.0, err_msg=ratio)
    assert (first[list(RATIOS)] == 1.0).all().all()
    # The report's points carry each axle's worst ratio, as the table has it.
    report = json.loads((matched / "report.json").read_text())
    assert report["damage"]["exponent"] == 5.0
    stages = report["matching"]["stages"]
    assert len(stages) == 6
    for st in stages:
        rows = ix[(ix.stage == st["stage"]) & (ix.sweep_axle == st["axle"])]
        worst = rows.assign(w=rows[list(RATIOS)].max(axis=1)).groupby(["point", "axle"], observed=True).w.max()
        for i, p in enumerate(st["points"]):
            assert p["relative_damage"] == [worst.loc[(i, "front")], worst.loc[(i, "rear")]], (st["stage"], st["axle"], i)


def test_a_damage_cap_binds_per_axle_and_is_reported(matched, tmp_path):
    """With limits.relative_damage, a cell is feasible exactly where it was and both axles'
    ratios are below the cap; the report names the axle of the cap."""
    ix = pd.read_parquet(matched / "indexes.parquet")
    first = ix[(ix.stage == "stiffness") & (ix.sweep_axle == "rear")]
    cell = ["point", "speed_kmh", "seed"]
    worst = first.assign(w=first[list(RATIOS)].max(axis=1)).groupby(cell).w.max()
    assert worst.max() > 1.1 * worst.min()
    cap = round(float(np.quantile(worst, 0.6)), 3)
    if cap == 1.0:
        cap = 1.001
    capped = run_scenario(tmp_path, matching_text(f"relative_damage = {cap!r}"), "--timeseries", "selected")
    cx = pd.read_parquet(capped / "indexes.parquet")
    b = cx[(cx.stage == "stiffness") & (cx.sweep_axle == "rear")]
    pd.testing.assert_frame_equal(first[list(RATIOS)].reset_index(drop=True), b[list(RATIOS)].reset_index(drop=True))
    free_cell = first.groupby(cell).feasible.first()
    capped_cell = b.groupby(cell).feasible.first()
    expected = free_cell & (worst < cap)
    assert (capped_cell == expected).all()
    assert (free_cell & ~expected).any(), "the cap binds somewhere"
    # In every sweep no feasible cell is above the cap on either axle.
    g = cx.assign(w=cx[list(RATIOS)].max(axis=1)).groupby(["stage", "sweep_axle", *cell], observed=True)
    assert not (g.feasible.first() & (g.w.max() >= cap)).any()
    report = json.loads((capped / "report.json").read_text())
    assert any("pseudo-damage per km < cap" in l and "(rear," in l for l in report["limits"])
    assert any("(front," in l for l in report["limits"] if "pseudo-damage" in l)
    # The design's damage per axle and speed against the initial selection's.
    rows = report["axle_damage"]
    assert {(r["axle"], r["speed_kmh"]) for r in rows} == {(a, v) for a in ["front", "rear"] for v in [20.0, 40.0]}
    # The design the stages end with: the last sweep's choice.
    design = cx[(cx.stage == "ratio") & (cx.sweep_axle == "front") & cx.chosen]
    for r in rows:
        at = design[(design.axle == r["axle"]) & (design.speed_kmh == r["speed_kmh"])]
        assert r["suspension_force_per_km"] == pytest.approx([at.suspension_damage_empty_per_km.mean(), at.suspension_damage_full_per_km.mean()], rel=1e-12)
        assert r["tire_force_ratio"] == [at.tire_damage_ratio_empty.max(), at.tire_damage_ratio_full.max()]
    text = (capped / "report.txt").read_text()
    assert "Load cycles" in text and f"(limit < {cap})" in text and "not a life" in text
    # spectra.parquet: the initial selection (the first sweep's start) and the design, per axle.
    sp = pd.read_parquet(capped / "spectra.parquet")
    assert set(zip(sp.stage, sp.role)) == {("stiffness", "start"), ("design", "start+chosen")}
    assert set(sp.axle) == {"front", "rear"}
    page = (capped / "report.html").read_text()
    assert 'data-figure="exceedance-front"' in page and 'data-figure="exceedance-rear"' in page
    assert page.count("Damage over the initial selection") == 6


def test_a_two_axle_damage_cap_needs_damage_and_an_initial_selection(tmp_path):
    text = matching_text("relative_damage = 1.5").replace(DAMAGE, "")
    refused(tmp_path, text, "relative_damage = 1.5", ["limits.relative_damage", "1.5", "add [damage]"])
    design = short(DESIGN, 2.0).replace("[limits]\n", "[limits]\nrelative_damage = 1.5\n") + DAMAGE
    (tmp_path / "d").mkdir()
    refused(tmp_path / "d", design, "relative_damage = 1.5", ["limits.relative_damage", "initial selection"])
    bad = short(DESIGN, 2.0) + DAMAGE.replace("5.0", "0.0")
    (tmp_path / "e").mkdir()
    refused(tmp_path / "e", bad, "exponent = 0.0", ["damage.exponent", "0"])


MAP = ROOT / "scenarios" / "truck_two_axle_map.toml"


def map_text():
    text = short(MAP, 4.0, seeds="[1]")
    text = re.sub(r"(?m)^x_coefficients = .*$", "x_coefficients = [0.6, 0.8, 1.0, 1.2, 1.4]", text)
    text = re.sub(r"(?m)^y_coefficients = .*$", "y_coefficients = [0.6, 1.0, 1.4]", text)
    return text.replace("[limits]\n", "[limits]\nrelative_damage = 1.1\n") + DAMAGE


def test_damage_is_a_two_axle_map_layer_and_a_pareto_axis_and_shards_merge(tmp_path):
    """A front × rear map alone with [damage]: each point's worst ratio over both axles is the
    table's (against the map's own start, the initial selection), the Pareto front is not
    dominated in comfort, road holding and damage, and two shards merge into the unsharded
    folder bit for bit."""
    text = map_text()
    (tmp_path / "one").mkdir()
    one = run_scenario(tmp_path / "one", text)
    ix = pd.read_parquet(one / "indexes.parquet")
    ix = ix[ix.stage == "map"]
    start = ix[ix.start].set_index(["axle", "speed_kmh", "seed"])
    assert (start[list(RATIOS)] == 1.0).all().all()
    worst = ix.assign(w=ix[list(RATIOS)].max(axis=1)).groupby("point").w.max()
    report = json.loads((one / "report.json").read_text())
    m = report["map"]
    assert m["relative_damage"] == worst.tolist()
    assert m["best_relative_damage"] == worst.loc[ix[ix.chosen].point.iloc[0]]
    assert "damage over the initial selection's (worst over both axles)" in (one / "report.txt").read_text()
    assert worst.max() > 1.1 > worst.min(), "the cap cuts the map"
    # Every feasible point is below the cap.
    feasible = ix.groupby("point").point_feasible.first()
    assert (worst[feasible] < 1.1).all()
    # The front weighs damage as a third axis: the feasible point that loads the parts least
    # is on it (nothing has less damage), and every point on it is feasible.
    ny = len(m["y_values"])
    at = lambda p: [m["x_values"][p // ny], m["y_values"][p % ny]]
    front = [list(p) for p in m["pareto"]]
    least = worst[feasible].idxmin()
    assert at(least) in front, (at(least), front)
    assert all(feasible[p] for p in worst.index if at(p) in front)
    page = (one / "report.html").read_text()
    assert "Rings: each point's worst pseudo-damage" in page
    scen = tmp_path / "s.toml"
    scen.write_text(text)
    out = tmp_path / "sharded"
    for i in range(2):
        subprocess.run([suspviz(), "run", str(scen), "--out", str(out), "--shard", f"{i}/2", "--quiet"], check=True)
    subprocess.run([suspviz(), "merge", str(out / "truck_two_axle_map"), "--quiet"], check=True)
    for table in ["indexes", "spectra", "timeseries"]:
        a = pd.read_parquet(one / f"{table}.parquet")
        b = pd.read_parquet(out / "truck_two_axle_map" / f"{table}.parquet")
        pd.testing.assert_frame_equal(a, b, check_exact=True, obj=table)
    assert json.loads((out / "truck_two_axle_map" / "report.json").read_text())["map"] == m


def test_each_axles_load_spectra_tab_draws_the_tables_exceedance(tmp_path):
    """sweeps.rrd, as rerun-sdk reads it: a `Load spectra` tab per axle, each counted force
    and load the initial selection's and the design's cumulative exceedance at each speed,
    log10 of spectra.parquet's cycles per km at 10000·log10 of each bin's lower edge in kN;
    and each sweep's tab plots each axle's damage ratio against the swept value."""
    from test_rrd import chunks, rerun_cli

    folder = run_scenario(tmp_path, matching_text(), "--timeseries", "selected")
    sp = pd.read_parquet(folder / "spectra.parquet")
    c = chunks(folder / "sweeps.rrd")
    seed = sp.seed.min()
    checked = 0
    for axle in ["front", "rear"]:
        for signal in ["suspension_force", "tire_force"]:
            for load in ["empty", "full"]:
                curves = [("stiffness", v) for v in (20.0, 40.0)] + [("design", v) for v in (20.0, 40.0)]
                tables = [
                    sp[(sp.axle == axle) & (sp.stage == stage) & (sp.speed_kmh == speed) & (sp.seed == seed) & (sp.load == load) & (sp.signal == signal)]
                    for stage, speed in curves
                ]
                assert_exceedance_drawn(c, f"/spectra/{axle}/{signal}/{load}", tables)
                checked += len(tables)
    assert checked == 2 * 2 * 2 * 4
    # Each sweep's damage plot: per point, each axle's worst ratio at each speed (worst seed,
    # load and force), front's speeds then rear's.
    ix = pd.read_parquet(folder / "indexes.parquet")
    sweeps = [(st, a) for st in ["stiffness", "damping", "ratio"] for a in ["rear", "front"]]
    for k, (stage, sweep_axle) in enumerate(sweeps):
        rows = [rb for static, rb in c[f"/sweep{k}/vehicle/damage/speeds"] if not static]
        got = [v for rb in rows for v in rb.column("Scalars:scalars").to_pylist()]
        t = ix[(ix.stage == stage) & (ix.sweep_axle == sweep_axle)]
        w = t.assign(w=t[list(RATIOS)].max(axis=1)).groupby(["point", "axle", "speed_kmh"], observed=True).w.max()
        want = [[w.loc[(p, a, v)] for a in ["front", "rear"] for v in (20.0, 40.0)] for p in sorted(set(t.point))]
        assert got == want, (stage, sweep_axle)
    p = subprocess.run([rerun_cli(), "rrd", "verify", str(folder / "sweeps.rrd")], capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr


def test_with_speed_shares_each_sweeps_damage_plot_draws_the_one_weighted_ratio(tmp_path):
    """With speed_shares an axle's damage ratio is one value over the speeds: each sweep's
    damage plot draws it once per axle, named share-weighted, instead of once per speed on
    top of each other."""
    from test_rrd import chunks

    text = matching_text().replace("exponent = 5.0\n", "exponent = 5.0\nspeed_shares = [0.25, 0.75]\n")
    folder = run_scenario(tmp_path, text, "--timeseries", "none")
    ix = pd.read_parquet(folder / "indexes.parquet")
    c = chunks(folder / "sweeps.rrd")
    sweeps = [(st, a) for st in ["stiffness", "damping", "ratio"] for a in ["rear", "front"]]
    for k, (stage, sweep_axle) in enumerate(sweeps):
        entity = c[f"/sweep{k}/vehicle/damage/speeds"]
        names = [n for static, rb in entity if static and "SeriesLines:names" in rb.schema.names for n in rb.column("SeriesLines:names").to_pylist()[0]]
        assert names == ["share-weighted, front", "share-weighted, rear"], names
        got = [v for static, rb in entity if not static for v in rb.column("Scalars:scalars").to_pylist()]
        t = ix[(ix.stage == stage) & (ix.sweep_axle == sweep_axle)]
        w = t.assign(w=t[list(RATIOS)].max(axis=1))
        # The same at every speed of a point and axle (the worst seed's).
        per_speed = w.groupby(["point", "axle", "speed_kmh"], observed=True).w.max().unstack()
        assert (per_speed.nunique(axis=1) == 1).all()
        want = [[per_speed.loc[(p, a)].iloc[0] for a in ["front", "rear"]] for p in sorted(set(t.point))]
        assert got == want, (stage, sweep_axle)


def test_a_design_alones_indexes_recording_has_each_axles_load_spectra(design):
    """A two-axle [design] alone has no sweeps.rrd: its indexes.rrd, as rerun-sdk reads it,
    carries the `Load spectra` tab per axle, each counted force and load the design's
    cumulative exceedance at each speed as spectra.parquet has it."""
    from test_rrd import chunks, rerun_cli

    folder, _ = design
    assert not (folder / "sweeps.rrd").exists()
    sp = pd.read_parquet(folder / "spectra.parquet")
    c = chunks(folder / "indexes.rrd")
    checked = 0
    for axle in ["front", "rear"]:
        for signal in ["suspension_force", "tire_force"]:
            for load in ["empty", "full"]:
                tables = [sp[(sp.axle == axle) & (sp.stage == "design") & (sp.speed_kmh == v) & (sp.load == load) & (sp.signal == signal)] for v in (20.0, 40.0)]
                path = f"/spectra/{axle}/{signal}/{load}"
                assert_exceedance_drawn(c, path, tables)
                # A time-series view draws the active timeline only: the recording's, speed_kmh.
                for static, rb in c[path]:
                    if not static:
                        assert rb.column("speed_kmh").to_pylist() == rb.column("range_log_kN_x10000").to_pylist()
                checked += len(tables)
    assert checked == 2 * 2 * 2 * 2
    p = subprocess.run([rerun_cli(), "rrd", "verify", str(folder / "indexes.rrd")], capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr


def test_speed_shares_weigh_a_two_axle_design_alone(tmp_path):
    """The shipped two-axle design with speed_shares: each axle's damage per km at one seed
    is Σ w_s·D_s over the speeds, as the quarter car's design alone has it."""
    text = short(DESIGN, 2.0) + DAMAGE + "speed_shares = [0.25, 0.75]\n"
    ix = pd.read_parquet(run_scenario(tmp_path, text, "--timeseries", "none") / "indexes.parquet")
    assert len(ix) == 4 and set(ix.stage) == {"design"}
    w = ix.speed_kmh.map({20.0: 0.25, 40.0: 0.75})
    for force in ("suspension", "tire"):
        for load in ("empty", "full"):
            per_speed, duty = f"{force}_damage_{load}_per_km", f"{force}_damage_duty_{load}_per_km"
            assert ix[per_speed].notna().all()
            want = (ix[per_speed] * w).groupby(ix.axle).transform("sum")
            np.testing.assert_allclose(ix[duty], want, rtol=1e-14, atol=0.0, err_msg=duty)
    assert ix[list(RATIOS)].isna().all().all()
