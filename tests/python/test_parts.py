"""Measured dampers and springs (docs/model.md §8.10): the shipped dyno scenario run from its
CSV files, its report read back against the files themselves (pandas), the recording moved
away from the files and still reported and re-simulated bit for bit, a measured part on
each axle of the two-axle truck, and every bad curve or key refused by name."""

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from conftest import CORNER, ROOT, design_block, html_design_block, refused, report_json, run_scenario, shortened, suspviz, without_sections

PARTS = ROOT / "scenarios" / "parts"


def curve(name: str, x: str) -> tuple[np.ndarray, np.ndarray]:
    df = pd.read_csv(PARTS / name, comment="#")
    return df[x].to_numpy(float), df["force_n"].to_numpy(float)


def dyno(tmp: Path, duration_s: float = 20.0) -> Path:
    """scenarios/dyno_damper.toml, shorter, run beside a copy of its parts."""
    shutil.copytree(PARTS, tmp / "parts")
    return run_scenario(tmp, shortened(ROOT / "scenarios" / "dyno_damper.toml", duration_s))


def test_the_dyno_scenario_starts_from_its_parts_and_orders_the_design(tmp_path):
    folder = dyno(tmp_path)
    r = report_json(folder)
    v, f = curve("truck_damper.csv", "velocity_m_s")
    vr = 0.52
    ct0, cc0 = np.interp(vr, v, f) / vr, -np.interp(-vr, v, f) / vr
    d = r["corner"]["damper_curve"]
    assert d["source"] == "parts/truck_damper.csv"
    assert d["force_velocity_n"] == [[a, b] for a, b in zip(v, f)]
    assert d["tension_ns_per_mm"] == pytest.approx(ct0 / 1e3, rel=1e-12)
    assert d["compression_ns_per_mm"] == pytest.approx(cc0 / 1e3, rel=1e-12)
    # The spring's nominal rate: the tangent where the curve carries the full-load weight.
    x, fk = curve("truck_spring.csv", "deflection_mm")
    weight = 4200.0 * 9.81  # g as docs/model.md takes it
    delta = np.interp(weight, fk, x)
    seg = np.searchsorted(x, delta)
    k0 = (fk[seg] - fk[seg - 1]) / (x[seg] - x[seg - 1])
    s = r["corner"]["spring_curve"]
    assert s["nominal_rate_n_per_mm"] == pytest.approx(k0, rel=1e-12)
    assert s["static_deflection_full_mm"] == pytest.approx(delta, rel=1e-12)
    assert "tangent rate" in r["corner"]["frequency_domain"] and "zero velocity" in r["corner"]["frequency_domain"]
    # The stages start from the parts as given: k0, c0 and the damper's own ratio.
    init = r["initial"]
    assert init["measured"] == {"spring": True, "damper": True, "ratio": pytest.approx(ct0 / cc0, rel=1e-12)}
    assert init["stiffness_n_per_mm"] == pytest.approx(k0, rel=1e-12)
    assert init["damping_ns_per_mm"] == pytest.approx(np.sqrt(ct0 * cc0) / 1e3, rel=1e-12)
    ix = pd.read_parquet(folder / "indexes.parquet")
    start = ix[(ix.stage == "stiffness") & ix.start].iloc[0]
    assert start.stiffness_n_per_mm == pytest.approx(k0, rel=1e-12)
    assert start.tension_damping_ns_per_mm == pytest.approx(ct0 / 1e3, rel=1e-12)
    assert start.compression_damping_ns_per_mm == pytest.approx(cc0 / 1e3, rel=1e-12)
    ratio = r["stages"][2]
    assert ratio["stage"] == "ratio" and ratio["start"] == pytest.approx(2.0, rel=1e-12)  # the listed ratio nearest 2.007
    # Every index is a number.
    assert ix[[f"index{i}" for i in range(1, 8)]].notna().all().all()
    # The design as ordered: scales of the curves, and the coefficients they give.
    des = r["design"]
    o = des["as_ordered"]
    rt = des["tension_damping_ns_per_mm"] * 1e3 / ct0
    rc = des["compression_damping_ns_per_mm"] * 1e3 / cc0
    assert o["damper"]["rebound_scale"] == pytest.approx(rt, rel=1e-12)
    assert o["damper"]["compression_scale"] == pytest.approx(rc, rel=1e-12)
    assert o["damper"]["scale"] == pytest.approx(np.sqrt(rt * rc), rel=1e-12)
    a = des["stiffness_n_per_mm"] / k0
    assert o["spring"]["scale"] == pytest.approx(a, rel=1e-12)
    d_full = np.interp(weight / a, fk, x)
    seg = np.searchsorted(x, d_full)
    assert o["spring"]["static_deflection_full_mm"] == pytest.approx(d_full, rel=1e-12)
    assert o["spring"]["tangent_rate_full_n_per_mm"] == pytest.approx(a * (fk[seg] - fk[seg - 1]) / (x[seg] - x[seg - 1]), rel=1e-12)
    # Every row of indexes.parquet orders its own design, from the curves themselves.
    rt = ix.tension_damping_ns_per_mm * 1e3 / ct0
    rc = ix.compression_damping_ns_per_mm * 1e3 / cc0
    np.testing.assert_allclose(ix.damper_rebound_scale, rt, rtol=1e-12)
    np.testing.assert_allclose(ix.damper_compression_scale, rc, rtol=1e-12)
    np.testing.assert_allclose(ix.damper_scale, np.sqrt(rt * rc), rtol=1e-12)
    a = ix.stiffness_n_per_mm.to_numpy() / k0
    np.testing.assert_allclose(ix.spring_scale, a, rtol=1e-12)
    d_full = np.interp(weight / a, fk, x)
    seg = np.searchsorted(x, d_full)
    np.testing.assert_allclose(ix.spring_static_deflection_full_mm, d_full, rtol=1e-12)
    np.testing.assert_allclose(ix.spring_tangent_rate_full_n_per_mm, a * (fk[seg] - fk[seg - 1]) / (x[seg] - x[seg - 1]), rtol=1e-12)
    assert ix.spring_scale.nunique() > 1 and ix.damper_scale.nunique() > 1  # the stages swept both
    text = subprocess.run([suspviz(), "report", str(folder)], check=True, capture_output=True, text=True).stdout
    assert "as ordered: damper: the measured curve ×" in text and "measured spring: parts/truck_spring.csv" in text


def test_a_moved_recording_reads_the_curves_it_ran_with(tmp_path):
    folder = dyno(tmp_path / "a", 10.0)
    moved = tmp_path / "elsewhere"
    shutil.copytree(folder, moved)
    shutil.rmtree(tmp_path / "a")
    meta = json.loads(__import__("pyarrow.parquet", fromlist=["x"]).read_schema(moved / "indexes.parquet").metadata[b"suspviz.parts"])
    assert meta["parts/truck_damper.csv"] == (PARTS / "truck_damper.csv").read_text()
    assert report_json(moved)["corner"]["spring_curve"]["source"] == "parts/truck_spring.csv"
    p = subprocess.run([suspviz(), "replay", "--verify", str(moved)], capture_output=True, text=True)
    assert p.returncode == 0 and "identically" in p.stdout, p.stderr


def test_the_ordered_design_run_alone_is_the_chosen_design(tmp_path):
    """The matching's chosen design, entered in [design] as the report orders it (the
    damper's rebound and compression scales, which the ratio stage split, and the spring's
    scale), runs as the design the matching chose: the same indexes at every speed."""
    folder = dyno(tmp_path / "a")
    o = report_json(folder)["design"]["as_ordered"]
    assert o["damper"]["rebound_scale"] != pytest.approx(o["damper"]["compression_scale"], rel=1e-3)  # split
    design = (
        "[design]\n"
        f"damper_rebound_scale = {o['damper']['rebound_scale']!r}\n"
        f"damper_compression_scale = {o['damper']['compression_scale']!r}\n"
        f"spring_scale = {o['spring']['scale']!r}\n"
    )
    text = without_sections(shortened(ROOT / "scenarios" / "dyno_damper.toml", 20.0), {"initial", "matching"})
    (tmp_path / "b").mkdir()
    shutil.copytree(PARTS, tmp_path / "b" / "parts")
    alone = run_scenario(tmp_path / "b", text.replace('name = "dyno_damper"', 'name = "alone"') + design)
    ix = pd.read_parquet(folder / "indexes.parquet")
    chosen = ix[(ix.stage == "ratio") & ix.chosen].sort_values(["speed_kmh", "seed"])
    one = pd.read_parquet(alone / "indexes.parquet").sort_values(["speed_kmh", "seed"])
    assert len(one) == len(chosen) == 4
    cols = [f"index{i}" for i in range(1, 8)] + ["tension_damping_ns_per_mm", "compression_damping_ns_per_mm", "stiffness_n_per_mm"]
    for c in cols + ["damper_rebound_scale", "damper_compression_scale", "spring_scale"]:
        np.testing.assert_allclose(one[c].to_numpy(float), chosen[c].to_numpy(float), rtol=1e-12, err_msg=c)
    d = report_json(alone)["design"]["as_ordered"]["damper"]
    assert d["ratio"] == pytest.approx(o["damper"]["ratio"], rel=1e-12)
    # The text report gives the same design as a [design] table to copy: its scales.
    block = design_block(folder)
    # The HTML report gives the same block, in a <pre> to copy.
    assert html_design_block(folder) == block
    assert block.splitlines()[0] == "[design]" and "damper_rebound_scale" in block and "tension_damping" not in block
    (tmp_path / "c").mkdir()
    shutil.copytree(PARTS, tmp_path / "c" / "parts")
    copied = run_scenario(tmp_path / "c", text.replace('name = "dyno_damper"', 'name = "copied"') + block)
    two = pd.read_parquet(copied / "indexes.parquet").sort_values(["speed_kmh", "seed"])
    for c in cols:
        np.testing.assert_allclose(two[c].to_numpy(float), chosen[c].to_numpy(float), rtol=1e-12, err_msg=c)


TWO_AXLE_PARTS = """
[axle.{axle}.damper]
force_velocity_n = [[-1.0, -{cc}], [0.0, 0.0], [1.0, {ct}]]
[axle.{axle}.spring]
force_deflection_n = [[0.0, 0.0], [500.0, {k500}]]
"""


def test_linear_curves_on_each_axle_reproduce_the_coefficients(tmp_path):
    """On the two-axle truck, each axle's linear curves in place of its coefficients give the
    same runs to 1e-12: the design's scales 1 are the coefficients exactly."""
    base = shortened(ROOT / "scenarios" / "truck_two_axle_design.toml", 20.0).replace("seeds = [1, 2, 3]", "seeds = [1]")
    head, design = base.split("[design.front]")
    coeffs = {"front": (260.0, 16.0, 8.0), "rear": (700.0, 30.0, 15.0)}
    parts = "".join(TWO_AXLE_PARTS.format(axle=a, k500=k * 500.0, ct=ct * 1e3, cc=cc * 1e3) for a, (k, ct, cc) in coeffs.items())
    measured = head.replace('name = "truck_two_axle_design"', 'name = "measured"') + parts + "[design.front]\n[design.rear]\n"
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    a = run_scenario(tmp_path / "a", base)
    b = run_scenario(tmp_path / "b", measured)
    ta, tb = pd.read_parquet(a / "indexes.parquet"), pd.read_parquet(b / "indexes.parquet")
    assert len(ta) == len(tb) > 0
    for c in [f"index{i}" for i in range(1, 8)] + ["seat_weighted_rms_empty_m_s2", "seat_weighted_rms_full_m_s2"]:
        np.testing.assert_allclose(tb[c], ta[c], rtol=1e-12, err_msg=c)
    np.testing.assert_allclose(tb.stiffness_n_per_mm, ta.stiffness_n_per_mm, rtol=1e-15)
    # Each axle's parts as given, ordered at scale 1; the coefficients' run has none.
    parts = {p["axle"]: p for p in report_json(b)["measured_parts"]}
    assert sorted(parts) == ["front", "rear"]
    for axle, (k, ct, cc) in coeffs.items():
        o = parts[axle]["as_ordered"]
        assert o["damper"]["scale"] == pytest.approx(1.0, rel=1e-12) and o["spring"]["scale"] == pytest.approx(1.0, rel=1e-12)
        assert parts[axle]["damper_curve"]["tension_ns_per_mm"] == pytest.approx(ct, rel=1e-12)
        assert parts[axle]["spring_curve"]["nominal_rate_n_per_mm"] == pytest.approx(k, rel=1e-12)
        assert parts[axle]["damper_curve"]["source"] == f"axle.{axle}.damper.force_velocity_n"
    order = ["damper_scale", "damper_rebound_scale", "damper_compression_scale", "spring_scale"]
    np.testing.assert_allclose(tb[order].to_numpy(float), 1.0, rtol=1e-12)
    for axle, (k, ct, cc) in coeffs.items():
        np.testing.assert_allclose(tb[tb.axle == axle].spring_tangent_rate_full_n_per_mm, k, rtol=1e-12)
    assert ta[order + ["spring_tangent_rate_full_n_per_mm", "spring_static_deflection_full_mm"]].isna().all().all()
    assert "zero velocity" in report_json(b)["measured_frequency_domain"]
    assert "measured_parts" not in report_json(a) and "measured_frequency_domain" not in report_json(a)


BAD = """
name = "bad_parts"
""" + CORNER + """[road]
kind = "random"
grade = "C"
duration_s = 5.0
[run]
speeds_kmh = [30.0]
dt_s = 0.0005
seeds = [1]
{design}
{parts}
"""

DESIGN = "[design]\nstiffness_n_per_mm = 500.0\ntension_damping_ns_per_mm = 40.0\ncompression_damping_ns_per_mm = 20.0"
SCALES = "[design]\ndamper_scale = 1.0"
SIDES = "[design]\ndamper_rebound_scale = 1.2"
GOOD_DAMPER = "[damper]\nforce_velocity_n = [[-1.0, -20000.0], [0.0, 0.0], [1.0, 40000.0]]"
GOOD_SPRING = "[spring]\nforce_deflection_n = [[0.0, 0.0], [100.0, 50000.0]]"


@pytest.mark.parametrize(
    "design,parts,key_line,expected",
    [
        # Not increasing, inline: the point is named by its index.
        (SCALES, "[damper]\nforce_velocity_n = [[-1.0, -20000.0], [0.0, 0.0], [0.5, 30000.0], [1.0, 25000.0]]",
         "force_velocity_n = [[-1.0, -20000.0], [0.0, 0.0], [0.5, 30000.0], [1.0, 25000.0]]", ["damper.force_velocity_n[3]", "[1, 25000]", "not monotonic"]),
        # Not through (0, 0).
        (SCALES, "[damper]\nforce_velocity_n = [[-1.0, -20000.0], [1.0, 40000.0]]",
         "force_velocity_n = [[-1.0, -20000.0], [1.0, 40000.0]]", ["damper.force_velocity_n", "[0.0, 0.0]"]),
        (SCALES, "[damper]\nforce_velocity_n = [[-1.0, -20000.0], [0.0, 10.0], [1.0, 40000.0]]",
         "force_velocity_n = [[-1.0, -20000.0], [0.0, 10.0], [1.0, 40000.0]]", ["damper.force_velocity_n[1]", "[0, 10]"]),
        # A curve with the knee keys.
        (SCALES, GOOD_DAMPER + "\nknee_velocity_m_s = 0.2", "knee_velocity_m_s = 0.2", ["damper.knee_velocity_m_s", "knee"]),
        # Inline and a file.
        (SCALES, GOOD_DAMPER + '\nfile = "d.csv"', 'file = "d.csv"', ["damper.file", "not both"]),
        # A file that is not there.
        (SCALES, '[damper]\nfile = "nowhere.csv"', 'file = "nowhere.csv"', ["damper.file", "nowhere.csv", "cannot be read"]),
        # The rating velocity without a curve.
        (DESIGN, "[damper]\nknee_velocity_m_s = 0.2\nslope_after_knee = 0.3\nrating_velocity_m_s = 0.52", "rating_velocity_m_s = 0.52", ["damper.rating_velocity_m_s", "no curve"]),
        (SCALES, GOOD_DAMPER + "\nrating_velocity_m_s = -0.5", "rating_velocity_m_s = -0.5", ["damper.rating_velocity_m_s", "-0.5", "> 0"]),
        # A spring curve with a levelled kind, and one not from (0, 0).
        ("[design]\nspring_scale = 1.0\ntension_damping_ns_per_mm = 40.0\ncompression_damping_ns_per_mm = 20.0", GOOD_SPRING + '\nkind = "levelled"', 'kind = "levelled"', ["spring.kind", "levelled"]),
        ("[design]\ntension_damping_ns_per_mm = 40.0\ncompression_damping_ns_per_mm = 20.0", "[spring]\nforce_deflection_n = [[-10.0, -5000.0], [0.0, 0.0], [100.0, 50000.0]]",
         "force_deflection_n = [[-10.0, -5000.0], [0.0, 0.0], [100.0, 50000.0]]", ["spring.force_deflection_n[0]", "starts at [0.0, 0.0]"]),
        # [design]: a coefficient of a measured part, a scale without one.
        ("[design]\nstiffness_n_per_mm = 500.0\ntension_damping_ns_per_mm = 40.0\ncompression_damping_ns_per_mm = 20.0", GOOD_DAMPER,
         "tension_damping_ns_per_mm = 40.0", ["design.tension_damping_ns_per_mm", "40", "damper_scale"]),
        (DESIGN + "\nspring_scale = 1.2", "", "spring_scale = 1.2", ["design.spring_scale", "1.2", "no curve"]),
        (SCALES + "\nstiffness_n_per_mm = 500.0", GOOD_DAMPER + "\n" + GOOD_SPRING, "stiffness_n_per_mm = 500.0", ["design.stiffness_n_per_mm", "spring_scale"]),
        (SCALES.replace("1.0", "0.0") + "\nstiffness_n_per_mm = 500.0", GOOD_DAMPER, "damper_scale = 0.0", ["design.damper_scale", "> 0"]),
        # Each side's scale: both or neither, not with the whole curve's, not without a curve.
        (SIDES + "\nstiffness_n_per_mm = 500.0", GOOD_DAMPER, "[design]",
         ["design.damper_compression_scale", "missing", "damper_rebound_scale = 1.2", "damper_scale"]),
        (SIDES + "\ndamper_compression_scale = 0.8\ndamper_scale = 1.0\nstiffness_n_per_mm = 500.0", GOOD_DAMPER, "damper_scale = 1.0",
         ["design.damper_scale", "not both"]),
        (SIDES + "\ndamper_scale = 1.0\nstiffness_n_per_mm = 500.0", GOOD_DAMPER, "damper_scale = 1.0",
         ["design.damper_scale", "1", "not both"]),
        (SIDES + "\ndamper_compression_scale = -0.8\nstiffness_n_per_mm = 500.0", GOOD_DAMPER, "damper_compression_scale = -0.8",
         ["design.damper_compression_scale", "-0.8", "> 0"]),
        (DESIGN + "\ndamper_rebound_scale = 1.2", "", "damper_rebound_scale = 1.2", ["design.damper_rebound_scale", "1.2", "no curve"]),
        # A point of three numbers (a bracket missing between two points) is not cut to two.
        (SCALES, "[damper]\nforce_velocity_n = [[-1.0, -20000.0, 0.0], [0.0, 0.0], [1.0, 40000.0]]",
         "force_velocity_n = [[-1.0, -20000.0, 0.0], [0.0, 0.0], [1.0, 40000.0]]", ["damper.force_velocity_n", "point 1", "[-1, -20000, 0]", "3 numbers"]),
        ("[design]\nspring_scale = 1.0\ntension_damping_ns_per_mm = 40.0\ncompression_damping_ns_per_mm = 20.0", "[spring]\nforce_deflection_n = [[0.0, 0.0, 5.0], [100.0, 50000.0]]",
         "force_deflection_n = [[0.0, 0.0, 5.0], [100.0, 50000.0]]", ["spring.force_deflection_n", "point 1", "3 numbers"]),
        (DESIGN, "[bump_stop]\nclearance_mm = 120.0\nforce_n = [[0.0, 0.0], [10.0, 4000.0, 20.0], [15000.0]]",
         "force_n = [[0.0, 0.0], [10.0, 4000.0, 20.0], [15000.0]]", ["bump_stop.force_n", "point 2", "3 numbers"]),
    ],
)
def test_bad_parts_are_refused_by_name(tmp_path, design, parts, key_line, expected):
    text = BAD.format(design=design, parts=parts)
    if "d.csv" in parts:
        (tmp_path / "d.csv").write_text("velocity_m_s,force_n\n0,0\n1,1\n")
    refused(tmp_path, text, key_line, expected)


@pytest.mark.parametrize(
    "csv,expected",
    [
        ("velocity_m_s,force_n\n-1,-100\n0,0\n0.5,abc\n", ["line 4", "force_n", '"abc"', "not a number"]),
        ("velocity_m_s,force_n\n-1,-100\n0,0\n0.5,300\n0.4,400\n", ["line 5", "[0.4, 400]", "increase strictly"]),
        ("# a comment\nspeed,force_n\n0,0\n1,100\n", ["no column \"velocity_m_s\""]),
        ("velocity_m_s,force_n\n-1,-100\n0,0,7\n", ["line 3", "3 fields"]),
        ("velocity_m_s,force_n\n", ["0 points"]),
        # Finite, but so large that the coefficients read from it overflow.
        ("velocity_m_s,force_n\n-1,-100\n0,0\n0.52,1.5e308\n", ["line 4", "[0.52, 1.5e308]", "out of range"]),
    ],
)
def test_a_bad_dyno_file_is_refused_with_its_line(tmp_path, csv, expected):
    (tmp_path / "dyno.csv").write_text(csv)
    text = BAD.format(design=SCALES + "\nstiffness_n_per_mm = 500.0", parts='[damper]\nfile = "dyno.csv"')
    refused(tmp_path, text, 'file = "dyno.csv"', ["damper.file", "dyno.csv"] + expected)


def test_the_page_draws_the_parts_as_given_and_as_chosen(tmp_path):
    folder = dyno(tmp_path, 10.0)
    html = subprocess.run([suspviz(), "report", str(folder), "--format", "html"], check=True, capture_output=True, text=True).stdout
    i = html.index('data-figure="parts"')
    fig = html[i : html.index("</figure>", i)]
    assert "Damper (parts/truck_damper.csv)" in fig and "Spring (parts/truck_spring.csv)" in fig
    assert "As ordered: damper: the measured curve" in html
    # The page without measured parts has no such figure.
    (tmp_path / "plain").mkdir()
    assert 'data-figure="parts"' not in subprocess.run(
        [suspviz(), "report", str(run_scenario(tmp_path / "plain", BAD.format(design=DESIGN, parts="").replace("bad_parts", "plain"))), "--format", "html"],
        check=True, capture_output=True, text=True,
    ).stdout


def test_a_map_over_the_ratio_starts_at_the_measured_dampers_own(tmp_path):
    """The map's reference point (its start, the objective's and the damage's reference) is
    the initial selection: with a measured damper its ratio is the damper's own, not 1."""
    shutil.copytree(PARTS, tmp_path / "parts")
    text = shortened(ROOT / "scenarios" / "dyno_damper.toml", 6.0, "[30.0]")
    head, rest = text.split("[matching]", 1)
    rest = rest.split("\n\n", 1)[1]
    text = head + '[map]\nx = "stiffness"\ny = "ratio"\nx_coefficients = [0.9, 1.0, 1.1]\ny_coefficients = [1.0, 2.0, 3.0]\n\n' + rest
    folder = run_scenario(tmp_path, text, "--timeseries", "none")
    v, f = curve("truck_damper.csv", "velocity_m_s")
    own = (np.interp(0.52, v, f) / 0.52) / (-np.interp(-0.52, v, f) / 0.52)
    assert 1.5 < own < 2.5, own
    ix = pd.read_parquet(folder / "indexes.parquet")
    start = ix[ix.start]
    assert len(start) == 1, start
    ratio = (start.tension_damping_ns_per_mm / start.compression_damping_ns_per_mm).iloc[0]
    assert ratio == pytest.approx(2.0, rel=1e-12), ratio


def test_a_long_dyno_export_runs_as_the_curve_it_samples(tmp_path):
    """A dyno's export of 61 points (more than the older 32-point cap), sampled on the shipped
    damper's own curve (its breakpoints among them, so the same piecewise-linear function),
    gives the shipped curve's runs: the extra points are collinear, so to rounding."""
    shutil.copytree(PARTS, tmp_path / "parts")
    v, f = curve("truck_damper.csv", "velocity_m_s")
    fine = np.union1d(v, np.linspace(v[0], v[-1], 55))
    assert 60 <= len(fine) <= 64, len(fine)
    (tmp_path / "parts" / "long_damper.csv").write_text(
        "velocity_m_s,force_n\n" + "".join(f"{float(x)!r},{float(np.interp(x, v, f))!r}\n" for x in fine)
    )
    base = shortened(ROOT / "scenarios" / "dyno_damper.toml", 6.0, "[30.0]")
    long = base.replace('name = "dyno_damper"', 'name = "long_damper"').replace("parts/truck_damper.csv", "parts/long_damper.csv")
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    shutil.copytree(PARTS, tmp_path / "a" / "parts")
    shutil.copytree(tmp_path / "parts", tmp_path / "b" / "parts")
    a = run_scenario(tmp_path / "a", base, "--timeseries", "none")
    b = run_scenario(tmp_path / "b", long, "--timeseries", "none")
    ta, tb = pd.read_parquet(a / "indexes.parquet"), pd.read_parquet(b / "indexes.parquet")
    assert len(ta) == len(tb) > 0
    for c in [f"index{i}" for i in range(1, 8)]:
        np.testing.assert_allclose(tb[c], ta[c], rtol=1e-9, err_msg=c)
    assert len(report_json(b)["corner"]["damper_curve"]["force_velocity_n"]) == len(fine)


def test_a_part_file_not_in_utf8_is_refused_at_its_line(tmp_path):
    """A dyno's export saved in Latin-1 (an é in a comment) is refused at the line that is
    not UTF-8, by name, with exit 2."""
    (tmp_path / "d.csv").write_bytes(b"velocity_m_s,force_n\n-1,-20000\n# caf\xe9\n0,0\n1,40000\n")
    text = BAD.format(design=SCALES + "\nstiffness_n_per_mm = 500.0", parts='[damper]\nfile = "d.csv"')
    refused(tmp_path, text, 'file = "d.csv"', ["damper.file", "d.csv: line 3", "not UTF-8", "save the file as UTF-8"])
