"""The matching on two axles (docs/model.md §10.7, §10.8), read back by pandas.

The shipped truck_two_axle.toml and truck_two_axle_map.toml, on a shorter road, are run by the
real binary. From indexes.parquet alone this test recomputes each sweep's verdicts (both
axles' Index4 and Index5 against their travel, the seat's a_w against its cap), its objective
(the seat's a_w empty and full and both axles' Index3, each normalised by the sweep's start
point), its choice and its feasible ranges with the edges interpolated on the margins, and
compares them with what the report says; and the initial selection with the paper's formulas.
"""

import math
import subprocess
import re
import tomllib

import numpy as np
import pandas as pd
import pytest

from conftest import ROOT, design_block, html_design_block, refused, report_json, run_scenario, suspviz, without_sections

MATCHING = ROOT / "scenarios" / "truck_two_axle.toml"
MAP = ROOT / "scenarios" / "truck_two_axle_map.toml"


def shorter(path):
    text = path.read_text()
    text = re.sub(r"duration_s = 30\.0", "duration_s = 6.0", text)
    text = re.sub(r"(?m)^speeds_kmh = .*$", "speeds_kmh = [20.0, 40.0]", text)
    text = re.sub(r"(?m)^seeds = .*$", "seeds = [1, 2]", text)
    return text


@pytest.fixture(scope="module")
def matched(tmp_path_factory):
    text = shorter(MATCHING)
    return run_scenario(tmp_path_factory.mktemp("matched"), text, "--timeseries", "none"), tomllib.loads(text)


@pytest.fixture(scope="module")
def hard(tmp_path_factory):
    """40 km/h on longer segments, three seeds: the empty rear tops out at every stiffness at
    c0, so both stiffness sweeps have a limit no point meets."""
    text = MATCHING.read_text()
    text = re.sub(r"duration_s = 30\.0", "duration_s = 20.0", text)
    text = re.sub(r"(?m)^speeds_kmh = .*$", "speeds_kmh = [40.0]", text)
    return run_scenario(tmp_path_factory.mktemp("hard"), text, "--timeseries", "none"), tomllib.loads(text)


@pytest.fixture(scope="module")
def mapped(tmp_path_factory):
    text = shorter(MAP)
    return run_scenario(tmp_path_factory.mktemp("mapped"), text, "--timeseries", "none"), tomllib.loads(text)


AXLES = ("front", "rear")


def limits(s):
    """The limits in the order suspviz checks them, each with its margin from a cell's rows."""
    out = []
    for a in AXLES:
        t = s["axle"][a]["travel_mm"]
        out.append((f"Index4 < 0 (tops out, {a}, empty)", lambda c, a=a, t=t: -c[a].index4 / t))
        out.append((f"Index5 > −travel (bump stop, {a}, full)", lambda c, a=a, t=t: (c[a].index5 + t) / t))
    cap = s.get("limits", {}).get("seat_weighted_rms_m_s2")
    if cap is not None:
        out.append((
            "seat a_w < cap (either load)",
            lambda c: (cap - max(c["front"].seat_weighted_rms_empty_m_s2, c["front"].seat_weighted_rms_full_m_s2)) / cap,
        ))
    return out


def swept_value(param, row):
    if param == "stiffness":
        return row.stiffness_n_per_mm
    if param == "damping":
        return math.sqrt(row.tension_damping_ns_per_mm * row.compression_damping_ns_per_mm)
    return row.ratio


def recompute(d, s, param, axle_of_value):
    """Per point (in point order): value, feasible, margins per limit, objective."""
    lims = limits(s)
    points = []
    cells_of = {}
    for p, g in d.groupby("point", sort=True):
        cells = {}
        for (v, seed), c in g.groupby(["speed_kmh", "seed"], sort=True):
            cells[(v, seed)] = {r.axle: r for r in c.itertuples()}
        cells_of[p] = cells
    start = int(d[d.start].point.iloc[0])
    ref = cells_of[start]

    def terms(c):
        f = c["front"]
        return [f.seat_weighted_rms_empty_m_s2, f.seat_weighted_rms_full_m_s2, c["front"].index3, c["rear"].index3]

    w = s["matching"].get("weights", {}) if "matching" in s else {}
    weights = [w.get("index1", 1.0), w.get("index2", 1.0), w.get("index3", 1.0)]
    for p, cells in cells_of.items():
        margins = [min(f(c) for c in cells.values()) for _, f in lims]
        feasible = all(all(f(c) > 0 for _, f in lims) for c in cells.values())
        obj = 0.0
        for key, c in cells.items():
            x, r = terms(c), terms(ref[key])
            n = [xi / ri if ri > 0 else 0.0 for xi, ri in zip(x, r)]
            parts = [n[0], n[1], 0.5 * (n[2] + n[3])]
            obj += sum(wi * pi for wi, pi in zip(weights, parts)) / sum(weights)
        obj /= len(cells)
        any_row = next(iter(cells.values()))[axle_of_value]
        points.append(dict(point=p, value=swept_value(param, any_row), feasible=feasible, margins=margins, objective=obj))
    return points, start, [name for name, _ in lims]


def ranges(points, names):
    """Contiguous feasible runs, edges where the violated limit's margin crosses zero (the
    crossing nearest the feasible point)."""

    def edge(bad, good):
        best = None
        for li, name in enumerate(names):
            mb, mg = bad["margins"][li], good["margins"][li]
            if mb > 0:
                continue
            t = mb / (mb - mg) if (math.isfinite(mb) and math.isfinite(mg) and mg > mb) else 1.0
            x = bad["value"] + min(max(t, 0.0), 1.0) * (good["value"] - bad["value"])
            if best is None or abs(x - good["value"]) < abs(best[0] - good["value"]):
                best = (x, name)
        return best

    out, i = [], 0
    while i < len(points):
        if not points[i]["feasible"]:
            i += 1
            continue
        lo = i
        while i + 1 < len(points) and points[i + 1]["feasible"]:
            i += 1
        hi = i
        low = (points[0]["value"], None) if lo == 0 else edge(points[lo - 1], points[lo])
        high = (points[hi]["value"], None) if hi + 1 == len(points) else edge(points[hi + 1], points[hi])
        out.append((low, high))
        i += 1
    return out


def test_initial_selection_is_the_papers_formulas_per_axle(matched):
    folder, s = matched
    rep = report_json(folder)
    for a in AXLES:
        load = s["vehicle"]["full"][f"{a}_axle_load_kg"]
        m = load / 2 - s["axle"][a]["unsprung_mass_kg"]
        f = s["initial"][f"{a}_frequency_hz"]
        zeta = s["initial"]["damping_ratio"]
        k0 = m * (2 * math.pi * f) ** 2
        c0 = 2 * zeta * math.sqrt(k0 * m)
        got = rep["initial"][a]
        assert got["stiffness_n_per_mm"] == pytest.approx(k0 / 1e3, rel=1e-12)
        assert got["damping_ns_per_mm"] == pytest.approx(c0 / 1e3, rel=1e-12)


@pytest.mark.parametrize("which", ["matched", "hard"])
def test_every_sweep_is_its_rows_recomputed(which, request):
    folder, s = request.getfixturevalue(which)
    d = pd.read_parquet(folder / "indexes.parquet")
    rep = report_json(folder)
    sweeps = list(dict.fromkeys(zip(d.stage, d.sweep_axle)))
    order = s["matching"]["axles"]
    assert sweeps == [(st, a) for st in ("stiffness", "damping", "ratio") for a in order]
    assert [(x["stage"], x["axle"]) for x in rep["stages"]] == sweeps
    # Every row describes one corner; each cell has both.
    assert set(d.axle) == set(AXLES)
    assert (d.groupby(["stage", "sweep_axle", "point", "speed_kmh", "seed"]).size() == 2).all()
    for (stage, axle), view in zip(sweeps, rep["stages"]):
        g = d[(d.stage == stage) & (d.sweep_axle == axle)]
        points, start, names = recompute(g, s, stage, axle)
        # Verdicts and objective, point by point.
        for p, pv in zip(points, view["points"]):
            rows = g[g.point == p["point"]]
            assert rows.point_feasible.iloc[0] == p["feasible"] == pv["feasible"], (stage, axle, p["point"])
            assert rows.objective.iloc[0] == pytest.approx(p["objective"], rel=1e-9)
            assert pv["value"] == pytest.approx(p["value"], rel=1e-12)
        assert points[start]["objective"] == pytest.approx(1.0, rel=1e-12)
        # The choice: feasible with the lowest objective (else the least violating).
        chosen = int(g[g.chosen].point.iloc[0])
        feasible = [p for p in points if p["feasible"]]
        if feasible:
            assert chosen == min(feasible, key=lambda p: p["objective"])["point"]
        else:
            # Limits no point meets cannot be mended by the sweep: the choice is the lowest
            # objective among the points that meet every other limit (else the least violating).
            hopeless = [li for li in range(len(names)) if all(p["margins"][li] <= 0 for p in points)]
            assert view["unreachable"] == [names[li] for li in hopeless]
            rest = [p for p in points if all(li in hopeless or m > 0 for li, m in enumerate(p["margins"]))]
            if hopeless and rest:
                assert chosen == min(rest, key=lambda p: p["objective"])["point"]
            else:
                assert chosen == max(points, key=lambda p: min(p["margins"]))["point"]
        # The ranges and the limit (with its axle) at each edge.
        mine = ranges(points, names)
        assert len(mine) == len(view["ranges"]), (stage, axle)
        for (low, high), r in zip(mine, view["ranges"]):
            assert r["low"] == pytest.approx(low[0], rel=1e-9)
            assert r["high"] == pytest.approx(high[0], rel=1e-9)
            assert r["low_limit"] == low[1]
            assert r["high_limit"] == high[1]
        # The next sweep starts from this one's choice.
        nxt = sweeps.index((stage, axle)) + 1
        if nxt < len(sweeps):
            ns, na = sweeps[nxt]
            start_rows = d[(d.stage == ns) & (d.sweep_axle == na) & d.start]
            chosen_rows = g[g.chosen]
            for a in AXLES:
                x = chosen_rows[chosen_rows.axle == a].iloc[0]
                y = start_rows[start_rows.axle == a].iloc[0]
                for col in ("stiffness_n_per_mm", "tension_damping_ns_per_mm", "compression_damping_ns_per_mm"):
                    assert x[col] == pytest.approx(y[col], rel=1e-12), (ns, na, a, col)
    if which == "hard":
        # The path where a sweep cannot mend a limit is the one checked here.
        assert any(v["unreachable"] for v in rep["stages"])
    # The report's design is the last sweep's choice.
    last = d[(d.stage == sweeps[-1][0]) & (d.sweep_axle == sweeps[-1][1]) & d.chosen]
    for a in AXLES:
        row = last[last.axle == a].iloc[0]
        assert rep["design"][a][0] == pytest.approx(row.stiffness_n_per_mm, rel=1e-12)
        assert rep["design"][a][1] == pytest.approx(row.tension_damping_ns_per_mm, rel=1e-12)


def test_the_quarter_cars_rows_have_no_sweep_axle(tmp_path):
    from conftest import shortened

    folder = run_scenario(tmp_path, shortened(ROOT / "scenarios" / "c_grade.toml", 4.0), "--timeseries", "none")
    d = pd.read_parquet(folder / "indexes.parquet")
    assert d.sweep_axle.isna().all()
    assert d.cg_rms_acceleration_empty_m_s2.isna().all()


def test_the_map_is_its_rows_recomputed(mapped):
    folder, s = mapped
    d = pd.read_parquet(folder / "indexes.parquet")
    rep = report_json(folder)
    m = rep["map"]
    assert (m["x"], m["y"]) == (s["map"]["x"], s["map"]["y"]) == ("front_stiffness", "rear_stiffness")
    assert set(d.stage) == {"map"}
    # A front × rear map varies no single axle.
    assert d.sweep_axle.isna().all()
    nx, ny = len(m["x_values"]), len(m["y_values"])
    assert d.point.nunique() == nx * ny
    # The rear stiffness along y, the front along x; x-major point numbers.
    for p, g in d.groupby("point"):
        i, j = divmod(p, ny)
        assert g[g.axle == "front"].stiffness_n_per_mm.iloc[0] == pytest.approx(m["x_values"][i], rel=1e-12)
        assert g[g.axle == "rear"].stiffness_n_per_mm.iloc[0] == pytest.approx(m["y_values"][j], rel=1e-12)
    s["matching"] = {}
    points, start, names = recompute(d, s, "stiffness", "front")
    feasible = [p["feasible"] for p in points]
    assert m["feasible_fraction"] == pytest.approx(sum(feasible) / len(feasible))
    # Each column's ranges along the rear stiffness.
    for i, col in enumerate(m["columns"]):
        column = points[i * ny:(i + 1) * ny]
        for p, y in zip(column, m["y_values"]):
            p["value"] = y
        mine = ranges(column, names)
        assert len(mine) == len(col["ranges"]), i
        for (low, high), r in zip(mine, col["ranges"]):
            assert r["low"] == pytest.approx(low[0], rel=1e-9)
            assert r["high"] == pytest.approx(high[0], rel=1e-9)
            assert (r["low_limit"], r["high_limit"]) == (low[1], high[1])
    # The best point is the feasible one with the lowest objective.
    if any(feasible):
        best = min((p for p in points if p["feasible"]), key=lambda p: p["objective"])
        i, j = divmod(best["point"], ny)
        assert m["best"] == pytest.approx([m["x_values"][i], m["y_values"][j]], rel=1e-12)


def test_sweeps_recording_holds_each_sweeps_rows(matched):
    """sweeps.rrd as rerun-sdk reads it: `rerun rrd verify` passes; each sweep's tab holds both
    axles' Index5 per speed, the lowest over the seeds of that sweep's rows, and the limit at
    the axle's travel."""
    import subprocess

    from test_rrd import chunks, rerun_cli

    folder, s = matched
    f = folder / "sweeps.rrd"
    r = subprocess.run([rerun_cli(), "rrd", "verify", str(f)], capture_output=True, text=True)
    assert r.returncode == 0, f"{r.stdout}\n{r.stderr}"
    c = chunks(f)
    d = pd.read_parquet(folder / "indexes.parquet")
    sweeps = list(dict.fromkeys(zip(d.stage, d.sweep_axle)))
    speeds = s["run"]["speeds_kmh"]
    for k, (stage, axle) in enumerate(sweeps):
        g = d[(d.stage == stage) & (d.sweep_axle == axle)]
        for a in AXLES:
            rows = [rb for static, rb in c[f"/sweep{k}/{a}/index5/speeds"] if not static]
            values = [v for rb in rows for v in rb.column("Scalars:scalars").to_pylist()]
            assert len(values) == g.point.nunique(), (stage, axle, a)
            for p, vals in enumerate(values):
                want = [g[(g.point == p) & (g.axle == a) & (g.speed_kmh == v)].index5.min() for v in speeds]
                assert vals == pytest.approx(want, rel=1e-12), (stage, axle, a, p)
            limit = [rb for static, rb in c[f"/sweep{k}/{a}/index5/limit"] if not static]
            assert limit[0].column("Scalars:scalars").to_pylist()[0][0] == -s["axle"][a]["travel_mm"]
    # The map's recording: one point per grid point, its best point labelled.
    assert "/report" in c


def test_the_page_has_a_section_per_sweep_in_chromium(matched, mapped, tmp_path):
    """The HTML page as headless Chromium renders it: a section per sweep with its figure, the
    initial selection, and the map's figure on the map's page."""
    import shutil
    import subprocess

    chrome = shutil.which("chromium") or shutil.which("chromium-browser")
    assert chrome, "headless Chromium is needed (the test script installs it)"
    for folder, want in ((matched[0], 6), (mapped[0], 0)):
        page = folder / "report.html"
        dom = subprocess.run(
            [chrome, "--headless", "--no-sandbox", "--disable-gpu", "--dump-dom", page.as_uri()],
            check=True, capture_output=True, text=True, timeout=120,
        ).stdout
        assert dom.count('<section class="sweep"') == want
        assert dom.count('data-figure="sweep') == want
        assert '<section class="initial">' in dom
        if want == 0:
            assert 'data-figure="map"' in dom and "rear f = front f" in dom
        else:
            for stage in ("stiffness", "damping", "ratio"):
                for axle in AXLES:
                    assert f'data-stage="{stage}" data-axle="{axle}"' in dom
        shot = tmp_path / f"{folder.name}.png"
        subprocess.run(
            [chrome, "--headless", "--no-sandbox", "--disable-gpu", f"--screenshot={shot}", "--window-size=1100,3000", page.as_uri()],
            check=True, capture_output=True, timeout=120,
        )
        assert shot.stat().st_size > 10_000


def test_each_sweeps_start_and_choice_have_their_time_series(tmp_path):
    """`--timeseries all` keeps each sweep's start and chosen point's time series too, named by
    stage, sweep_axle, point and role; a choice's series is the next sweep's start's, sample
    for sample, and the last choice's is the design's. The default keeps the design's."""
    text = shorter(MATCHING)
    (tmp_path / "selected").mkdir()
    (tmp_path / "all").mkdir()
    default = run_scenario(tmp_path / "selected", text)
    assert set(pd.read_parquet(default / "timeseries.parquet", columns=["stage"]).stage) == {"design"}
    folder = run_scenario(tmp_path / "all", text, "--timeseries", "all")
    d = pd.read_parquet(folder / "indexes.parquet")
    ts = pd.read_parquet(folder / "timeseries.parquet")
    assert ts.sweep_axle[ts.stage == "design"].isna().all()
    sweeps = list(dict.fromkeys(zip(d.stage, d.sweep_axle)))
    cols = ["speed_kmh", "seed", "load", "axle", "t_s", "sprung_acceleration_m_s2", "suspension_deformation_mm", "seat_acceleration_m_s2", "pitch_mrad"]

    def series(stage, axle, role):
        sel = (ts.stage == stage) & (ts.role.astype(str).str.contains(role))
        if axle is not None:
            sel &= ts.sweep_axle == axle
        return ts[sel][cols].reset_index(drop=True)

    for k, (stage, axle) in enumerate(sweeps):
        g = d[(d.stage == stage) & (d.sweep_axle == axle)]
        start, chosen = int(g[g.start].point.iloc[0]), int(g[g.chosen].point.iloc[0])
        rows = ts[(ts.stage == stage) & (ts.sweep_axle == axle)]
        assert set(rows.point) == {start, chosen}, (stage, axle)
        assert not series(stage, axle, "start").empty and not series(stage, axle, "chosen").empty
        if k + 1 < len(sweeps):
            nxt = series(*sweeps[k + 1], "start")
            pd.testing.assert_frame_equal(series(stage, axle, "chosen"), nxt, check_exact=True)
    pd.testing.assert_frame_equal(series(*sweeps[-1], "chosen"), series("design", None, "chosen"), check_exact=True)


def test_the_reported_design_run_alone_is_the_last_sweeps_choice(matched, tmp_path):
    """The text report's [design.front] and [design.rear], copied into the truck's scenario
    without its [initial] and [matching], run the design the six sweeps chose: the same
    indexes and seat figures at every speed, seed and axle."""
    folder, _ = matched
    block = design_block(folder)
    # The HTML report gives the same block, in a <pre> to copy.
    assert html_design_block(folder) == block
    assert [l for l in block.splitlines() if l.startswith("[")] == ["[design.front]", "[design.rear]"]
    text = without_sections(shorter(MATCHING), {"initial", "matching"})
    alone = run_scenario(tmp_path, text.replace('name = "truck_two_axle"', 'name = "alone"') + block, "--timeseries", "none")
    d = pd.read_parquet(folder / "indexes.parquet")
    last = list(dict.fromkeys(zip(d.stage, d.sweep_axle)))[-1]
    keys = ["speed_kmh", "seed", "axle"]
    chosen = d[(d.stage == last[0]) & (d.sweep_axle == last[1]) & d.chosen].sort_values(keys).reset_index(drop=True)
    one = pd.read_parquet(alone / "indexes.parquet").sort_values(keys).reset_index(drop=True)
    assert len(one) == len(chosen) == 8 and set(one.stage) == {"design"}
    assert (one[keys] == chosen[keys]).all().all()
    cols = [f"index{i}" for i in range(1, 8)] + ["stiffness_n_per_mm", "tension_damping_ns_per_mm", "compression_damping_ns_per_mm", "seat_weighted_rms_full_m_s2"]
    for c in cols:
        np.testing.assert_allclose(one[c].to_numpy(float), chosen[c].to_numpy(float), rtol=1e-12, err_msg=c)


FRONT_DESIGN = "[design.front]\nstiffness_n_per_mm = 260.0\ntension_damping_ns_per_mm = 16.0\ncompression_damping_ns_per_mm = 8.0\n"


def test_one_axles_design_beside_the_matching_is_refused_for_the_conflict(tmp_path):
    """One axle's [design.*] beside [matching] is the conflict with the stages (exit 2, at
    [matching]), not a missing [design.rear]."""
    text = MATCHING.read_text() + "\n" + FRONT_DESIGN
    refused(tmp_path, text, "[matching]", ["matching", "not allowed with [design.front]"])


@pytest.mark.parametrize("given,missing", [("front", "rear"), ("rear", "front")])
def test_one_axles_design_alone_names_the_other(tmp_path, given, missing):
    """A design alone on one axle is refused at that table, naming the other axle's table."""
    text = without_sections(MATCHING.read_text(), {"initial", "matching"}) + "\n" + FRONT_DESIGN.replace("front", given)
    refused(tmp_path, text, f"[design.{given}]", [f"design.{missing}", f"[design.{given}] is given without [design.{missing}]"])


def test_the_stages_bounce_and_pitch_are_the_modes_tables(matched):
    """Each sweep's vehicle figures give the bounce and pitch modes as frequency.parquet gives
    them, an overdamped one included (its oscillator's ω, flagged), never a null: the last
    sweep's choice is the design whose modes the table holds, value for value. The text
    report marks an overdamped one."""
    folder, _ = matched
    modes = pd.read_parquet(folder / "frequency.parquet").set_index(["load", "mode"])
    r = report_json(folder)
    for st in r["stages"]:
        f = st["figures"]
        for key in ("bounce_hz", "pitch_hz"):
            assert all(isinstance(v, float) and v > 0 for v in f[key]), (st["stage"], st["axle"], key, f[key])
    f = r["stages"][-1]["figures"]
    for i, load in enumerate(("empty", "full")):
        for mode in ("bounce", "pitch"):
            assert f[f"{mode}_hz"][i] == modes.loc[(load, mode), "frequency_hz"], (load, mode)
            assert f[f"{mode}_overdamped"][i] == bool(modes.loc[(load, mode), "overdamped"]), (load, mode)
    overdamped = [(st, i) for st in r["stages"] for i in range(2) if st["figures"]["pitch_overdamped"][i]]
    # The empty truck's pitch is overdamped (its light rear on the full load's dampers).
    assert overdamped, [st["figures"] for st in r["stages"]]
    text = subprocess.run([suspviz(), "report", str(folder)], check=True, capture_output=True, text=True).stdout
    st, i = overdamped[0]
    assert f"{st['figures']['pitch_hz'][i]:.2f} (overdamped)" in text


def test_a_step_too_coarse_for_a_maps_extreme_damper_names_it(tmp_path):
    """A map out to 300 × the rear damping makes the rear damper set the fastest root: the
    step refusal names the rear axle's damping as the map makes it and says the design is the
    plan's most extreme, so a narrower grid is named as the other remedy (exit 2, at dt_s)."""
    text = MAP.read_text()
    text = re.sub(r"(?ms)^\[map\].*?(?=^\[|\Z)", "[map]\nx = \"rear_damping\"\ny = \"front_stiffness\"\nx_coefficients = [1.0, 300.0]\ny_coefficients = [1.0]\n\n", text)
    dt = next(l for l in text.splitlines() if l.startswith("dt_s"))
    refused(tmp_path, text, dt, ["run.dt_s", "fastest vehicle (rear axle)", "N·s/mm", "the plan's most extreme", "a narrower grid"])


def test_an_empty_design_names_both_tables(tmp_path):
    """An empty [design] on a two-axle vehicle asks for both axles' tables."""
    text = without_sections(MATCHING.read_text(), {"initial", "matching"}) + "\n[design]\n"
    refused(tmp_path, text, "[design]", ["design", "gives [design.front] and [design.rear]"])
