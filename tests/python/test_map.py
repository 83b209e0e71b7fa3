"""A design-space map and many seeds as the clients see them: pandas reads the map's rows,
the Rerun viewer's file holds the Map tab (a heatmap per index with its scale, the limits'
contours, the region's outline, the stages' path, the best point, the Pareto front) and the
seeds' band in the sweeps, and headless Chromium shows the map in the HTML report."""

import subprocess
from pathlib import Path

import pandas as pd
import pyarrow.parquet as pq
import pytest
from rerun.experimental import RrdReader

from conftest import ROOT, report_json, run_scenario, shortened, suspviz
from test_html import Sections, browse, console_messages
from test_rrd import rerun_cli

SEEDS = 7
NX, NY = 9, 7


@pytest.fixture(scope="module")
def study(tmp_path_factory) -> Path:
    """c_grade on a shorter road with seven seeds, the stages, then a 9 x 7 map."""
    text = shortened(ROOT / "scenarios" / "c_grade.toml", 12.0, "[20.0, 40.0]")
    text = text.replace('name = "c_grade"', 'name = "map_study"')
    text = "\n".join(f"seeds = {list(range(1, SEEDS + 1))}" if line.startswith("seeds") else line for line in text.splitlines()) + "\n"
    text += (
        '\n[map]\nx = "stiffness"\ny = "damping"\n'
        "x_coefficients = { from = 0.5, to = 1.5, step = 0.125 }\n"
        "y_coefficients = { from = 0.6, to = 1.5, step = 0.15 }\n"
    )
    return run_scenario(tmp_path_factory.mktemp("map_study"), text)


def static_chunks(path: Path) -> dict:
    out = {}
    for ch in RrdReader(str(path)).stream():
        if ch.is_static:
            out.setdefault(ch.entity_path, []).append(ch.to_record_batch())
    return out


def test_pandas_reads_the_map(study):
    ix = pd.read_parquet(study / "indexes.parquet")
    m = ix[ix.stage == "map"]
    assert len(m) == NX * NY * 2 * SEEDS
    assert m.stiffness_n_per_mm.nunique() == NX
    damping = (m.tension_damping_ns_per_mm * m.compression_damping_ns_per_mm) ** 0.5
    assert damping.round(9).nunique() == NY
    assert m.y_coefficient.notna().all() and ix[ix.stage != "map"].y_coefficient.isna().all()
    assert ((ix.seed_share >= 0) & (ix.seed_share <= 1)).all()
    # The map's feasible share as the report states it.
    share = m.groupby("point").point_feasible.first().mean()
    assert abs(report_json(study)["map"]["feasible_fraction"] - share) < 1e-12
    meta = pq.read_schema(study / "indexes.parquet").field("y_coefficient").metadata
    assert b"map" in meta[b"description"]


def test_the_map_tab_is_in_the_recording(study):
    sweeps = study / "sweeps.rrd"
    subprocess.run([rerun_cli(), "rrd", "verify", str(sweeps)], check=True, capture_output=True)
    c = static_chunks(sweeps)
    panels = [f"index{k}" for k in range(1, 8)] + ["objective", "seed_share"]
    for p in panels:
        heat = c.get(f"/map/{p}/heat")
        assert heat, f"no heatmap for {p}"
        fmt = heat[0].column("Image:format").to_pylist()[0][0]
        # The map's cells, then two columns of gap and two of colour bar.
        assert (fmt["width"], fmt["height"]) == (NX + 4, NY), fmt
        buf = heat[0].column("Image:buffer").to_pylist()[0][0]
        assert len(buf) == (NX + 4) * NY * 4
        labels = c[f"/map/{p}/axes"][0].column("Points2D:labels").to_pylist()[0]
        assert any("stiffness [N/mm]" in s for s in labels) and any("damping" in s for s in labels), labels
        assert f"/map/{p}/feasible" in c, "the region's outline"
        assert any(k.startswith(f"/map/{p}/limits/") for k in c), "the limits' contours"
        assert f"/map/{p}/stages/path" in c and f"/map/{p}/best" in c
    assert "/map/pareto/front/points" in c and "/map/pareto/feasible" in c


def test_many_seeds_draw_a_band(study):
    c = static_chunks(study / "sweeps.rrd")
    names = [n for b in c["/stiffness/index1/speeds"] if "SeriesLines:names" in b.schema.names for n in b.column("SeriesLines:names").to_pylist()[0]]
    assert len(names) == 3 * 2, names
    assert sum(f"min–max of {SEEDS} seeds" in n for n in names) == 4 and sum("median" in n for n in names) == 2, names


def test_the_html_report_shows_the_map(study, tmp_path):
    page = tmp_path / "map.html"
    subprocess.run([suspviz(), "report", str(study), "--format", "html", "-o", str(page)], check=True)
    p = browse(page, "--dump-dom")
    assert console_messages(p.stderr) == []
    dom = Sections()
    dom.feed(p.stdout)
    assert dom.order == ["stiffness", "damping", "ratio", "map", "design-summary"], dom.order
    assert dom.svgs["map"] == 1 and dom.drawn["map"] > NX * NY, (dom.svgs, dom.drawn)
    text = page.read_text()
    assert "map&#39;s best against the sequential choice" in text or "map's best against the sequential choice" in text
    # The seeds' band: one shaded polygon per speed and panel at least.
    assert text.count("<polygon") >= 2 * 7 * 3
