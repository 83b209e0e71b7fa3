"""suspviz's rainflow counter against the `rainflow` package from PyPI (ASTM E1049-85 §5.4.4),
on random series written as CSV and Parquet and counted by `suspviz rainflow`; and a recorded
time series of a real run counted both ways."""

import base64
import json
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
import rainflow

from conftest import CORNER, assert_exceedance_drawn, refused, report_json, run_scenario, suspviz


def count(path: Path, column: str, *extra: str) -> dict:
    p = subprocess.run(
        [suspviz(), "rainflow", str(path), "--column", column, "--format", "json", *extra],
        check=True,
        capture_output=True,
        text=True,
    )
    return json.loads(p.stdout)


def reference(series, m: float, ref: float):
    cycles = [tuple(c) for c in rainflow.extract_cycles(list(series))]
    damage = 0.0
    for rng, _mean, n, _i, _j in cycles:
        damage += n * (rng / ref) ** m
    return cycles, damage


def series_of(kind: str, rng: np.random.Generator, n: int) -> np.ndarray:
    if kind == "walk":
        return np.cumsum(rng.normal(0.0, 300.0, n))
    if kind == "noise":
        return rng.normal(0.0, 1000.0, n)
    if kind == "ties":
        # Few distinct values: repeated samples and equal ranges, where the rules' ties matter.
        return rng.integers(-4, 5, n).astype(float)
    raise ValueError(kind)


@pytest.mark.parametrize("kind", ["walk", "noise", "ties"])
@pytest.mark.parametrize("fmt", ["csv", "parquet"])
def test_random_series_count_as_the_pypi_package_counts_them(tmp_path, kind, fmt):
    rng = np.random.default_rng(20261222 + len(kind) + len(fmt))
    for trial in range(4):
        x = series_of(kind, rng, int(rng.integers(2, 20000)))
        f = tmp_path / f"s{trial}.{fmt}"
        df = pd.DataFrame({"t_s": np.arange(len(x)) * 1e-3, "force_n": x})
        if fmt == "csv":
            # repr-exact: the values read back are the same doubles.
            with f.open("w") as out:
                out.write("t_s,force_n\n")
                for t, v in zip(df.t_s, df.force_n):
                    out.write(f"{t!r},{float(v)!r}\n")
        else:
            df.to_parquet(f)
        m = float(rng.choice([3.0, 5.0, 8.0]))
        got = count(f, "force_n", "--exponent", str(m))
        want, damage = reference(x.tolist(), m, 1000.0)
        assert got["samples"] == len(x)
        cycles = [tuple(c) for c in got["cycle_list"]]
        assert len(cycles) == len(want)
        # Range, mean, count and both turning points' sample indexes, bit for bit.
        assert cycles == [(float(r), float(mu), float(n), int(i), int(j)) for r, mu, n, i, j in want]
        assert got["cycles"] == sum(c[2] for c in want)
        assert got["pseudo_damage"] == pytest.approx(damage, rel=1e-12, abs=0.0)


def test_where_counts_one_run_of_a_long_table(tmp_path):
    rng = np.random.default_rng(7)
    parts = []
    for run in range(3):
        for load in ["empty", "full"]:
            x = np.cumsum(rng.normal(0, 1, 3000))
            parts.append(pd.DataFrame({"run": run, "load": load, "speed_kmh": 40.0 + 20 * run, "v": x}))
    df = pd.concat(parts, ignore_index=True)
    f = tmp_path / "t.parquet"
    df.to_parquet(f)
    got = count(f, "v", "--where", "speed_kmh=60", "--where", "load=full", "--reference", "1")
    sub = df[(df.speed_kmh == 60.0) & (df.load == "full")].v.tolist()
    want, damage = reference(sub, 5.0, 1.0)
    assert got["samples"] == len(sub) == 3000
    assert [tuple(c) for c in got["cycle_list"]] == [tuple(float(v) if k < 3 else int(v) for k, v in enumerate(c)) for c in want]
    assert got["pseudo_damage"] == pytest.approx(damage, rel=1e-12)


def test_a_recorded_run_counts_as_the_pypi_package_counts_it(two_seeds):
    """A real run's time series (as it was written) counted by both."""
    ts = two_seeds / "timeseries.parquet"
    df = pd.read_parquet(ts)
    start = df[df.role.astype(str).str.contains("start")]
    stage, point = start.stage.iloc[0], start.point.iloc[0]
    one = df[(df.speed_kmh == df.speed_kmh.iloc[-1]) & (df.seed == df.seed.iloc[-1]) & (df.load == "full") & (df.stage == stage) & (df.point == point)]
    assert len(one) > 100
    got = count(
        ts,
        "suspension_deformation_mm",
        "--where", f"speed_kmh={float(one.speed_kmh.iloc[0])!r}",
        "--where", f"seed={one.seed.iloc[0]}",
        "--where", "load=full",
        "--where", f"stage={stage}",
        "--where", f"point={point}",
        "--reference", "1",
    )
    want, damage = reference(one.suspension_deformation_mm.tolist(), 5.0, 1.0)
    assert got["samples"] == len(one)
    assert len(got["cycle_list"]) == len(want) > 10
    assert [c[:3] for c in got["cycle_list"]] == [list(map(float, c[:3])) for c in want]
    assert got["pseudo_damage"] == pytest.approx(damage, rel=1e-12)


@pytest.mark.parametrize(
    "content,args,expected",
    [
        ("t,f\n0,1\n1,nan\n", ["--column", "f"], ["x.csv: line 3", "f", "nan"]),
        ("t,f\n0,1\n1,2\n", ["--column", "g"], ["x.csv", "no column \"g\"", "t, f"]),
        ("t,f\n0,1\n1\n", ["--column", "f"], ["x.csv: line 3", "1 fields"]),
        ("t,f\n0,1\n1,2\n", ["--column", "f", "--exponent", "-1"], ["--exponent", "-1"]),
        ("t,f\n0,1\n1,2\n", ["--column", "f", "--where", "t"], ["--where", "COLUMN=VALUE"]),
        ("t,f\n0,1\n1,2\n", ["--column", "f", "--where", "t=7"], ["no rows where t=7"]),
        # Finite samples whose range, or whose damage, is beyond the largest number.
        ("t,f\n0,1e308\n1,-1e308\n2,1e308\n3,-1e308\n", ["--column", "f"], ["x.csv", "\"f\"", "too large to count"]),
        ("t,f\n0,1e200\n1,-1e200\n2,1e200\n", ["--column", "f"], ["x.csv", "\"f\"", "pseudo-damage overflows", "--reference"]),
        # A reference so small that the damage overflows is quoted short, not in 330 digits.
        ("t,f\n0,1\n1,-1\n2,1\n", ["--column", "f", "--reference", "1e-308"], ["pseudo-damage overflows", "--reference 1e-308 "]),
        ("f,f\n1,10\n2,30\n", ["--column", "f"], ["x.csv", "\"f\" more than once"]),
    ],
)
def test_bad_input_is_refused_with_file_line_key_and_value(tmp_path, content, args, expected):
    f = tmp_path / "x.csv"
    f.write_text(content)
    p = subprocess.run([suspviz(), "rainflow", str(f), *args], capture_output=True, text=True)
    assert p.returncode == 2, p.stderr
    assert p.stdout == ""
    for e in expected:
        assert e in p.stderr, (e, p.stderr)
    assert "panicked" not in p.stderr


@pytest.mark.parametrize("header", ["\ufefft,f", 't,"f"'])
def test_a_byte_order_mark_and_quoted_names_are_read_as_the_names(tmp_path, header):
    f = tmp_path / "h.csv"
    f.write_text(f"{header}\n0,1\n1,-1\n2,1\n", encoding="utf-8")
    p = subprocess.run([suspviz(), "rainflow", str(f), "--column", "f", "--where", "t=1", "--format", "json"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["samples"] == 1


def test_a_dictionary_encoded_column_of_numbers_counts_as_its_values(tmp_path):
    """A column of numbers stored as a dictionary of them (pyarrow's `dictionary_encode`, a
    pandas categorical of numbers converted by pyarrow): counted as the plain column is, and
    as the PyPI package counts it."""
    x = np.round(series_of("walk", np.random.default_rng(7), 400), -2)
    plain, cat = tmp_path / "plain.parquet", tmp_path / "cat.parquet"
    pd.DataFrame({"f": x}).to_parquet(plain)
    pq.write_table(pa.table({"f": pa.array(x).dictionary_encode()}), cat)
    # The file's Arrow schema, as suspviz reads it (pyarrow's reader decodes it to doubles).
    stored = pa.ipc.read_schema(pa.py_buffer(base64.b64decode(pq.read_metadata(cat).metadata[b"ARROW:schema"])))
    assert str(stored.field("f").type).startswith("dictionary<values=double"), stored
    a, b = count(plain, "f"), count(cat, "f")
    want, damage = reference(x.tolist(), 5.0, 1000.0)
    for k in ("samples", "cycles", "pseudo_damage", "cycle_list"):
        assert b[k] == a[k], k
    assert [tuple(c) for c in b["cycle_list"]] == [(float(r), float(mu), float(n), int(i), int(j)) for r, mu, n, i, j in want]
    assert b["pseudo_damage"] == pytest.approx(damage, rel=1e-12, abs=0.0)


def test_a_null_in_parquet_names_its_record(tmp_path):
    f = tmp_path / "n.parquet"
    pd.DataFrame({"f": [1.0, 2.0, None, 4.0]}).to_parquet(f)
    p = subprocess.run([suspviz(), "rainflow", str(f), "--column", "f"], capture_output=True, text=True)
    assert p.returncode == 2
    assert "record 3" in p.stderr and "f = null" in p.stderr, p.stderr  # 1-based, as the tables name records



DAMAGE_SCENARIO = """
name = "damage_design"
""" + CORNER + """[road]
kind = "random"
grade = "C"
duration_s = 8.0
{road_extra}
[run]
speeds_kmh = [30.0, 60.0]
dt_s = 0.001
warmup_s = 1.0
seeds = [3]
[design]
stiffness_n_per_mm = 300.0
tension_damping_ns_per_mm = 40.0
compression_damping_ns_per_mm = 20.0
{extra}
[damage]
exponent = {m}
"""


def damage_run(tmp: Path, m: float, extra: str = "", road_extra: str = "") -> Path:
    from conftest import run_scenario

    text = DAMAGE_SCENARIO.format(m=m, extra=extra, road_extra=road_extra)
    return run_scenario(tmp, text, "--timeseries", "all", "--decimate", "1")


@pytest.mark.parametrize(
    "m,extra",
    [
        (5.0, ""),
        # A corner with elements, and a slope that is not whole (powf, not repeated squaring).
        (4.5, "[bump_stop]\nclearance_mm = 160.0\nforce_n = [[0.0, 0.0], [10.0, 4000.0], [20.0, 15000.0]]\n[tire]\nlift_off = true\n"),
    ],
)
def test_streaming_damage_is_the_count_of_the_recorded_forces(tmp_path, m, extra):
    """The damage counted as the run stepped equals the PyPI package's count of the forces the
    run recorded at --decimate 1 (every step after the warm-up), per km."""
    folder = damage_run(tmp_path, m, extra)
    ts = pd.read_parquet(folder / "timeseries.parquet")
    ix = pd.read_parquet(folder / "indexes.parquet")
    assert ts.suspension_force_n.notna().all() and ts.tire_force_n.notna().all()
    checked = 0
    for (speed, load), run in ts[ts.t_s > 1.0 + 0.5e-3].groupby(["speed_kmh", "load"], observed=True):
        row = ix[ix.speed_kmh == speed].iloc[0]
        km = speed / 3.6 * (8.0 - 1.0) / 1000.0
        assert len(run) == 7000
        for signal, column in [("suspension_force_n", "suspension_damage"), ("tire_force_n", "tire_damage")]:
            _, damage = reference(run[signal].tolist(), m, 1000.0)
            got = row[f"{column}_{load}_per_km"]
            assert damage > 0
            assert got == pytest.approx(damage / km, rel=1e-11), (speed, load, signal)
            checked += 1
    assert checked == 2 * 2 * 2


def test_spectra_are_the_binned_counts_of_the_recorded_forces(tmp_path):
    """spectra.parquet's histogram of each traced run is the PyPI package's cycles of the
    forces the run recorded at --decimate 1, binned by 0.25 kN, with its per-km and
    exceedance columns; at the default decimation the spectra are the same (they count every
    step, not the samples kept)."""
    folder = damage_run(tmp_path, 5.0)
    ts = pd.read_parquet(folder / "timeseries.parquet")
    sp = pd.read_parquet(folder / "spectra.parquet")
    assert set(sp.signal) == {"suspension_force", "tire_force"}
    np.testing.assert_allclose(sp.range_high_kn - sp.range_low_kn, 0.25, rtol=1e-12)
    checked = 0
    for (speed, load), run in ts[ts.t_s > 1.0 + 0.5e-3].groupby(["speed_kmh", "load"], observed=True):
        km = speed / 3.6 * (8.0 - 1.0) / 1000.0
        for signal, column in [("suspension_force", "suspension_force_n"), ("tire_force", "tire_force_n")]:
            got = sp[(sp.speed_kmh == speed) & (sp.load == load) & (sp.signal == signal)].sort_values("range_low_kn")
            want = {}
            for rng, count in rainflow.count_cycles(run[column].tolist()):
                b = int(np.floor(rng / 250.0))
                want[b] = want.get(b, 0.0) + count
            bins = np.rint(got.range_low_kn.to_numpy() / 0.25).astype(int)
            # Every bin up to the largest range, the empty ones with 0 cycles.
            assert list(bins) == list(range(max(want) + 1)), (speed, load, signal)
            assert got.cycles.tolist() == [want.get(b, 0.0) for b in bins], (speed, load, signal)
            np.testing.assert_allclose(got.cycles_per_km, got.cycles / km, rtol=1e-12)
            np.testing.assert_allclose(got.exceedance_per_km, got.cycles[::-1].cumsum()[::-1] / km, rtol=1e-12)
            checked += 1
    assert checked == 2 * 2 * 2
    # The default run records fewer samples; the spectra stay the count of every step.
    (tmp_path / "decimated").mkdir()
    from conftest import run_scenario

    other = run_scenario(tmp_path / "decimated", DAMAGE_SCENARIO.format(m=5.0, extra="", road_extra=""))
    # (The role: with every run traced only the start is marked before the analysis.)
    pd.testing.assert_frame_equal(pd.read_parquet(other / "spectra.parquet").drop(columns="role"), sp.drop(columns="role"))
    # Without time series, no spectra (nothing is recorded).
    (tmp_path / "none").mkdir()
    bare = run_scenario(tmp_path / "none", DAMAGE_SCENARIO.format(m=5.0, extra="", road_extra=""), "--timeseries", "none")
    assert not (bare / "spectra.parquet").exists()


def test_damage_changes_no_other_value(tmp_path):
    """[damage] counts; it does not change a single bit of what the run computed without it."""
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    with_damage = damage_run(tmp_path / "a", 5.0)
    from conftest import run_scenario

    text = DAMAGE_SCENARIO.format(m=5.0, extra="", road_extra="").split("[damage]")[0]
    without = run_scenario(tmp_path / "b", text, "--timeseries", "all", "--decimate", "1")
    a = pd.read_parquet(with_damage / "indexes.parquet")
    b = pd.read_parquet(without / "indexes.parquet")
    damage_cols = [c for c in a.columns if c.endswith("_per_km") and "_duty_" not in c]
    assert b[damage_cols].isna().all().all() and a[damage_cols].notna().all().all()
    # A design alone has no initial selection to compare with, nor speed shares.
    compared = [c for c in a.columns if "_damage_ratio_" in c or "_duty_" in c]
    assert len(compared) == 8 and a[compared].isna().all().all() and b[compared].isna().all().all()
    # The paper's model reports no tire force; with [damage] it is counted, and so reported.
    for c in b.columns:
        if c in damage_cols or c.startswith("peak_tire_force"):
            continue
        assert a[c].equals(b[c]), c
    ta = pd.read_parquet(with_damage / "timeseries.parquet")
    tb = pd.read_parquet(without / "timeseries.parquet")
    for c in ["sprung_displacement_mm", "unsprung_displacement_mm", "sprung_acceleration_m_s2", "suspension_deformation_mm", "tire_load_coefficient"]:
        assert ta[c].equals(tb[c]), c
    assert tb.suspension_force_n.isna().all() and tb.tire_force_n.isna().all()


@pytest.mark.parametrize(
    "damage,expected",
    [
        ("exponent = 0.0", ["damage.exponent", "0", "> 0"]),
        ("exponent = 5.0\nsignals = []", ["damage.signals", "counts nothing"]),
        ("exponent = 5.0\nsignals = [\"tire_force\", \"frame\"]", ["damage.signals[1]", "\"frame\""]),
        ("exponent = 5.0\nsignals = [\"tire_force\", \"tire_force\"]", ["damage.signals[1]", "twice"]),
        ("exponent = 25.0", ["damage.exponent", "at most 20"]),
        ("exponent = 5.0\nlimit = 2", ["limit"]),
    ],
)
def test_bad_damage_keys_are_refused_with_the_line(tmp_path, damage, expected):
    text = DAMAGE_SCENARIO.format(m=5.0, extra="", road_extra="").replace("exponent = 5.0", damage)
    # The offending key is the snippet's last line.
    refused(tmp_path, text, damage.splitlines()[-1], expected)


MATCHING_DAMAGE = """
name = "damage_matching"
""" + CORNER + """{cap}
[road]
kind = "random"
grade = "C"
duration_s = 8.0
[run]
speeds_kmh = [30.0, 60.0]
dt_s = 0.001
warmup_s = 1.0
seeds = [3, 4]
[initial]
full_load_frequency_hz = 1.8
damping_ratio = 0.4136
[matching]
stiffness_coefficients = [0.6, 0.8, 1.0, 1.2, 1.4]
damping_coefficients = [0.6, 1.0, 1.4]
ratios = [1.0, 2.0, 3.0]
[damage]
exponent = 5.0
"""

RATIOS = {
    "suspension_damage_ratio_empty": "suspension_damage_empty_per_km",
    "suspension_damage_ratio_full": "suspension_damage_full_per_km",
    "tire_damage_ratio_empty": "tire_damage_empty_per_km",
    "tire_damage_ratio_full": "tire_damage_full_per_km",
}


def test_relative_damage_is_over_the_initial_selection_and_caps_feasibility(tmp_path):
    """Every row's damage ratio is its damage per km over the initial selection's (the
    stiffness stage's start point) at the same speed and seed, in every stage; with
    limits.relative_damage a row is feasible exactly where it was without the cap and its
    worst ratio is below the cap."""
    (tmp_path / "free").mkdir()
    (tmp_path / "capped").mkdir()
    free = run_scenario(tmp_path / "free", MATCHING_DAMAGE.format(cap=""))
    ix = pd.read_parquet(free / "indexes.parquet")
    reference = ix[(ix.stage == "stiffness") & ix.start].set_index(["speed_kmh", "seed"])
    assert len(reference) == 4
    for ratio, damage in RATIOS.items():
        assert ix[ratio].notna().all(), ratio
        want = ix[damage].to_numpy() / reference.loc[list(zip(ix.speed_kmh, ix.seed)), damage].to_numpy()
        np.testing.assert_allclose(ix[ratio].to_numpy(), want, rtol=1e-15, atol=0.0, err_msg=ratio)
    assert (ix[(ix.stage == "stiffness") & ix.start][list(RATIOS)] == 1.0).all().all()
    worst = ix[list(RATIOS)].max(axis=1)
    # The damage moves with the design, far enough for a cap between the points to bind.
    stiff = ix.stage == "stiffness"
    assert worst[stiff].max() > 1.2 * worst[stiff].min()
    # A cap between the points' worst ratios (not 1, the start's own, so no margin is 0).
    cap = round(float(np.quantile(worst[stiff], 0.6)), 3)
    if cap == 1.0:
        cap = 1.001

    capped = run_scenario(tmp_path / "capped", MATCHING_DAMAGE.format(cap=f"relative_damage = {cap!r}"))
    cx = pd.read_parquet(capped / "indexes.parquet")
    # The stiffness stage sweeps the same points against the same reference.
    a, b = ix[stiff].reset_index(drop=True), cx[cx.stage == "stiffness"].reset_index(drop=True)
    pd.testing.assert_frame_equal(a[list(RATIOS)], b[list(RATIOS)])
    expected = a.feasible & (a[list(RATIOS)].max(axis=1) < cap)
    assert (b.feasible == expected).all()
    assert (a.feasible & ~expected).any(), "the cap binds somewhere"
    # In every stage, no feasible row is above the cap.
    assert not (cx.feasible & (cx[list(RATIOS)].max(axis=1) >= cap)).any()
    # The report states the limit, and the chosen point's ratios are the table's.
    p = subprocess.run([suspviz(), "report", str(capped)], capture_output=True, text=True, check=True)
    assert f"< {cap} × the initial selection's" in p.stdout, p.stdout
    report = json.loads(
        subprocess.run([suspviz(), "report", str(capped), "--format", "json"], capture_output=True, text=True, check=True).stdout
    )
    assert report["damage"]["relative_damage_cap"] == cap
    assert "damage over the initial selection's per point" in p.stdout
    for st in report["stages"]:
        # Each point's worst ratio, against the swept value.
        rows = cx[cx.stage == st["stage"]]
        want = rows.assign(w=rows[list(RATIOS)].max(axis=1)).groupby("point").w.max().tolist()
        assert st["relative_damage"] == want, st["stage"]
        rows = cx[(cx.stage == st["stage"]) & cx.chosen]
        for cell in st["chosen_indexes"]:
            row = rows[(rows.speed_kmh == cell["speed_kmh"]) & (rows.seed == cell["seed"])]
            for ratio in RATIOS:
                assert cell[ratio] == row[ratio].item(), (st["stage"], ratio)
    # The page draws the ratios against each stage's swept value, with the cap.
    html = capped / "report.html"
    subprocess.run([suspviz(), "report", str(capped), "--format", "html", "-o", str(html)], check=True)
    page = html.read_text()
    assert page.count('aria-label="Pseudo-damage over the initial selection') == 3
    assert "<h2>Load cycles</h2>" in page


@pytest.mark.parametrize(
    "cap,without_damage,expected",
    [
        ("relative_damage = 1.5", True, ["limits.relative_damage", "1.5", "add [damage]"]),
        ("relative_damage = 0.0", False, ["limits.relative_damage", "0", "> 0"]),
        ("relative_damage = nan", False, ["limits.relative_damage", "NaN"]),
    ],
)
def test_a_bad_relative_damage_cap_is_refused_with_the_line(tmp_path, cap, without_damage, expected):
    text = MATCHING_DAMAGE.format(cap=cap)
    if without_damage:
        text = text.replace("[damage]\nexponent = 5.0\n", "")
    refused(tmp_path, text, cap, expected)


def test_a_relative_damage_cap_on_a_design_alone_is_refused(tmp_path):
    text = DAMAGE_SCENARIO.format(m=5.0, extra="", road_extra="").replace(
        "travel_mm = 150.0", "travel_mm = 150.0\nrelative_damage = 1.5"
    )
    refused(tmp_path, text, "relative_damage = 1.5", ["limits.relative_damage", "initial selection"])


DUTY = {
    "suspension_damage_duty_empty_per_km": "suspension_damage_empty_per_km",
    "suspension_damage_duty_full_per_km": "suspension_damage_full_per_km",
    "tire_damage_duty_empty_per_km": "tire_damage_empty_per_km",
    "tire_damage_duty_full_per_km": "tire_damage_full_per_km",
}


def test_speed_shares_weigh_the_damage_over_the_speeds(tmp_path):
    """With speed_shares a point's damage per km at one seed is Σ w_s·D_s over the speeds, the
    ratios compare those sums with the initial selection's, and the cap caps them."""
    shares = {30.0: 0.25, 60.0: 0.75}
    text = MATCHING_DAMAGE.format(cap="relative_damage = 1.1").replace(
        "exponent = 5.0\n", "exponent = 5.0\nspeed_shares = [0.25, 0.75]\n"
    )
    folder = run_scenario(tmp_path, text)
    ix = pd.read_parquet(folder / "indexes.parquet")
    w = ix.speed_kmh.map(shares)
    keys = ["stage", "point", "seed"]
    for duty, per_speed in DUTY.items():
        want = (ix[per_speed] * w).groupby([ix[k] for k in keys], observed=True).transform("sum")
        np.testing.assert_allclose(ix[duty], want, rtol=1e-14, atol=0.0, err_msg=duty)
    reference = ix[(ix.stage == "stiffness") & ix.start].groupby("seed").first()
    for (ratio, _), duty in zip(RATIOS.items(), DUTY):
        want = ix[duty].to_numpy() / reference.loc[ix.seed, duty].to_numpy()
        np.testing.assert_allclose(ix[ratio], want, rtol=1e-15, atol=0.0, err_msg=ratio)
        # One mission, one ratio: the same at every speed of a point and seed.
        assert (ix.groupby(keys, observed=True)[ratio].nunique() == 1).all()
    worst = ix[list(RATIOS)].max(axis=1)
    assert not (ix.feasible & (worst >= 1.1)).any()
    assert (worst >= 1.1).any() and (worst < 1.1).any(), "the cap binds and passes"
    out = subprocess.run([suspviz(), "report", str(folder)], capture_output=True, text=True, check=True).stdout
    assert "share-weighted" in out and "0.25 at 30 km/h" in out, out
    # The sweeps' damage plots draw that one ratio once per seed, named for what it is, not
    # once per speed on top of each other: in Rerun...
    from test_rrd import chunks

    over = "share-weighted over 30 km/h × 0.25, 60 km/h × 0.75"
    c = chunks(folder / "sweeps.rrd")
    for stage in ["stiffness", "damping", "ratio"]:
        entity = c[f"/{stage}/damage/speeds"]
        names = [n for static, rb in entity if static and "SeriesLines:names" in rb.schema.names for n in rb.column("SeriesLines:names").to_pylist()[0]]
        assert names == [f"share-weighted · seed {s}" for s in (3, 4)], names
        got = [v for static, rb in entity if not static for row in rb.column("Scalars:scalars").to_pylist() for v in row]
        t = ix[ix.stage == stage]
        want = t.assign(w=t[list(RATIOS)].max(axis=1)).groupby(["point", "seed"]).w.max().unstack().values.ravel()
        assert got == pytest.approx(list(want), rel=1e-12), stage
    # ... and on the report's page, whose legend gives the shares instead of the speeds.
    html = folder / "report.html"
    subprocess.run([suspviz(), "report", str(folder), "--format", "html", "-o", str(html)], check=True)
    figures = [f for f in html.read_text().split("<svg")[1:] if 'aria-label="Pseudo-damage over the initial selection' in f[:400]]
    assert len(figures) == 3
    for f in figures:
        assert over in f and ">30 km/h<" not in f and ">60 km/h<" not in f, f[:400]
    # Without shares the duty columns are null.
    (tmp_path / "plain").mkdir()
    plain = pd.read_parquet(run_scenario(tmp_path / "plain", MATCHING_DAMAGE.format(cap="")) / "indexes.parquet")
    assert plain[list(DUTY)].isna().all().all()


def test_speed_shares_weigh_a_design_alone(tmp_path):
    """A [design] alone with speed_shares: its damage per km at one seed is Σ w_s·D_s over its
    own speeds, and its ratios stay null (no initial selection to compare with)."""
    text = DAMAGE_SCENARIO.format(m=5.0, extra="", road_extra="").replace(
        "exponent = 5.0\n", "exponent = 5.0\nspeed_shares = [0.25, 0.75]\n"
    )
    ix = pd.read_parquet(run_scenario(tmp_path, text, "--timeseries", "none") / "indexes.parquet")
    assert len(ix) == 2 and set(ix.stage) == {"design"}
    w = ix.speed_kmh.map({30.0: 0.25, 60.0: 0.75})
    for duty, per_speed in DUTY.items():
        assert ix[per_speed].notna().all(), per_speed
        np.testing.assert_allclose(ix[duty], (ix[per_speed] * w).sum(), rtol=1e-14, atol=0.0, err_msg=duty)
    assert ix[list(RATIOS)].isna().all().all()


@pytest.mark.parametrize(
    "shares,expected",
    [
        ("speed_shares = [0.25, 0.65]", ["damage.speed_shares", "sum to 0.9", "must sum to 1"]),
        ("speed_shares = [1.0]", ["damage.speed_shares", "1 shares for 2 speeds"]),
        ("speed_shares = [1.25, -0.25]", ["damage.speed_shares[1]", "-0.25"]),
    ],
)
def test_bad_speed_shares_are_refused_with_the_line(tmp_path, shares, expected):
    text = MATCHING_DAMAGE.format(cap="").replace("exponent = 5.0\n", f"exponent = 5.0\n{shares}\n")
    refused(tmp_path, text, shares, expected)


def test_load_spectra_tab_draws_the_tables_exceedance(tmp_path):
    """sweeps.rrd's load spectra, as rerun-sdk reads them: for each counted force and load,
    the chosen design's and the initial selection's cumulative exceedance, log10 of the
    table's cycles per km at 10000·log10 of each bin's lower edge in kN; the page draws them
    too."""
    from test_rrd import chunks, rerun_cli

    folder = run_scenario(tmp_path, MATCHING_DAMAGE.format(cap=""))
    sp = pd.read_parquet(folder / "spectra.parquet")
    ix = pd.read_parquet(folder / "indexes.parquet")
    first = ix[(ix.stage == "stiffness") & ix.start].point.iloc[0]
    last = ix[(ix.stage == "ratio") & ix.chosen].point.iloc[0]
    seed = sp.seed.min()
    c = chunks(folder / "sweeps.rrd")
    for signal in ["suspension_force", "tire_force"]:
        for load in ["empty", "full"]:
            # Series: initial at each speed, then chosen at each speed.
            curves = [("stiffness", first, v) for v in (30.0, 60.0)] + [("ratio", last, v) for v in (30.0, 60.0)]
            tables = [
                sp[(sp.stage == stage) & (sp.point == point) & (sp.speed_kmh == speed) & (sp.seed == seed) & (sp.load == load) & (sp.signal == signal)]
                for stage, point, speed in curves
            ]
            assert_exceedance_drawn(c, f"/chosen/spectra/{signal}/{load}", tables)
    # Each stage tab's damage plot: per grid point, one value per speed and seed, the cell's
    # worst ratio over loads and forces.
    for stage in ["stiffness", "damping", "ratio"]:
        rows = [rb for static, rb in c[f"/{stage}/damage/speeds"] if not static]
        got = [v for rb in rows for v in rb.column("Scalars:scalars").to_pylist()]
        t = ix[ix.stage == stage]
        want = t.assign(w=t[list(RATIOS)].max(axis=1)).sort_values(["point", "speed_kmh", "seed"]).groupby("point").w.apply(list).tolist()
        assert len(got) == len(want), stage
        for g, w in zip(got, want):
            assert sorted(g) == pytest.approx(sorted(w), rel=1e-12), stage
    p = subprocess.run([rerun_cli(), "rrd", "verify", str(folder / "sweeps.rrd")], capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr
    html = folder / "report.html"
    subprocess.run([suspviz(), "report", str(folder), "--format", "html", "-o", str(html)], check=True)
    assert 'data-figure="exceedance"' in html.read_text()


MAP_DAMAGE = """
[map]
x = "stiffness"
y = "damping"
x_coefficients = { from = 0.6, to = 1.4, step = 0.2 }
y_coefficients = { from = 0.6, to = 1.4, step = 0.2 }
"""


def test_damage_is_a_map_layer_and_a_pareto_axis(tmp_path):
    """On a map with [damage], each point's relative damage (its worst ratio to the initial
    selection's) is the worst of its rows in indexes.parquet, its cap bounds the map's
    feasibility, the Pareto front is non-dominated in comfort, road holding and damage, and
    sweeps.rrd and the page draw the layer."""
    from test_rrd import chunks

    text = MATCHING_DAMAGE.format(cap="relative_damage = 1.1") + MAP_DAMAGE
    folder = run_scenario(tmp_path, text)
    ix = pd.read_parquet(folder / "indexes.parquet")
    m = ix[ix.stage == "map"]
    worst = m.assign(w=m[list(RATIOS)].max(axis=1)).groupby("point").w.max()
    assert not (m.feasible & (m[list(RATIOS)].max(axis=1) >= 1.1)).any()
    rep = report_json(folder)
    front = rep["map"]["pareto_front"]
    assert front, "a feasible map has a front"
    by_xy = m.groupby("point").first()
    for p in front:
        point = by_xy[(by_xy.stiffness_n_per_mm == p["stiffness_n_per_mm"]) & (by_xy.tension_damping_ns_per_mm == p["tension_damping_ns_per_mm"])].index.item()
        assert p["relative_damage"] == worst[point]
        assert p["feasible"]
    key = lambda p: (p["ride_comfort"], p["road_holding"], p["relative_damage"])
    for a in front:
        for b in front:
            ka, kb = key(a), key(b)
            assert not (all(x <= y for x, y in zip(kb, ka)) and kb != ka), (a, b)
    c = chunks(folder / "sweeps.rrd")
    assert any(p.startswith("/map/relative_damage") for p in c), sorted(p for p in c if p.startswith("/map"))[:20]
    html = folder / "report.html"
    subprocess.run([suspviz(), "report", str(folder), "--format", "html", "-o", str(html)], check=True)
    assert "Damage over the initial selection" in html.read_text()
    # Without [damage] the map's JSON has no damage key (the reports of other scenarios keep
    # their bytes).
    (tmp_path / "plain").mkdir()
    plain = run_scenario(tmp_path / "plain", MATCHING_DAMAGE.format(cap="").replace("[damage]\nexponent = 5.0\n", "") + MAP_DAMAGE)
    assert all("relative_damage" not in p for p in report_json(plain)["map"]["pareto_front"])


def test_a_sharded_damage_map_merges_into_the_unsharded_folder(tmp_path):
    """A map alone with [damage] and the cap, in two shards and merged: the ratios (null in
    the shards, which have no reference) and the spectra are the unsharded run's, bit for bit."""
    text = MATCHING_DAMAGE.format(cap="relative_damage = 1.1").split("[matching]")[0]
    text += "[damage]\nexponent = 5.0\n" + MAP_DAMAGE.replace('y = "damping"\n', 'y = "damping"\nratio = 1.5\n')
    (tmp_path / "one").mkdir()
    one = run_scenario(tmp_path / "one", text)
    scen = tmp_path / "s.toml"
    scen.write_text(text)
    out = tmp_path / "sharded"
    for i in range(2):
        subprocess.run([suspviz(), "run", str(scen), "--out", str(out), "--shard", f"{i}/2", "--quiet"], check=True)
    shard = pd.read_parquet(out / "damage_matching" / "shards" / "0-of-2" / "indexes.parquet")
    assert shard[list(RATIOS)].isna().all().all() and shard["suspension_damage_empty_per_km"].notna().all()
    subprocess.run([suspviz(), "merge", str(out / "damage_matching"), "--quiet"], check=True)
    for table in ["indexes", "spectra", "timeseries"]:
        a = pd.read_parquet(one / f"{table}.parquet")
        b = pd.read_parquet(out / "damage_matching" / f"{table}.parquet")
        pd.testing.assert_frame_equal(a, b, check_exact=True)
    assert pd.read_parquet(one / "indexes.parquet")[list(RATIOS)].notna().all().all()


def test_damage_shares_near_the_largest_double_stay_finite(tmp_path):
    """A pseudo-damage near the largest double (ranges of 1e6 at slope 51: each cycle 1e306)
    is a finite total, and its histogram's shares are finite and sum to 100 %: 100 times a
    bin's damage overflowed to `inf %` before the share was taken first."""
    f = tmp_path / "big.csv"
    f.write_text("f\n" + "\n".join(["0", "1e6"] * 4 + ["0"]) + "\n")
    p = subprocess.run([suspviz(), "rainflow", str(f), "--column", "f", "--exponent", "51", "--reference", "1"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "inf" not in p.stdout and "NaN" not in p.stdout, p.stdout
    rows = [l for l in p.stdout.splitlines() if l.rstrip().endswith("%") and "…" in l]
    assert rows, p.stdout
    shares = [float(l.split()[-2]) for l in rows]
    assert sum(shares) == pytest.approx(100.0, abs=0.05), p.stdout
