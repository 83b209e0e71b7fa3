"""`suspviz report` on a two-axle folder, rebuilt from its indexes.parquet as the quarter car's
is: the same report as the run rendered, in every format, for each plan (six sweeps, a map, a
design alone, with [damage] and its load spectra); a value edited in the table changes what
the report decides; a table that no longer holds the plan is refused by name (exit 2)."""

import json
import re
import shutil
import subprocess

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from conftest import ROOT, run_scenario, suspviz
from test_two_axle_damage import matching_text, short

MATCHING = ROOT / "scenarios" / "truck_two_axle.toml"
MAP = ROOT / "scenarios" / "truck_two_axle_map.toml"
DESIGN = ROOT / "scenarios" / "truck_two_axle_design.toml"
FILES = {"table": "report.txt", "markdown": "report.md", "json": "report.json", "html": "report.html"}


@pytest.fixture(scope="module")
def folders(tmp_path_factory):
    """One folder per plan: the six sweeps, the map (after its sweeps), a design alone with
    its time series, and the sweeps with [damage] and their load spectra."""
    runs = {
        "sweeps": (short(MATCHING, 3.0, seeds="[1, 2]"), "none"),
        "map": (short(MAP, 3.0), "none"),
        "design": (short(DESIGN, 3.0, seeds="[1, 2]"), "selected"),
        "damage": (matching_text(), "selected"),
    }
    return {
        name: run_scenario(tmp_path_factory.mktemp(name), text, "--timeseries", ts)
        for name, (text, ts) in runs.items()
    }


def report(folder, fmt="table"):
    return subprocess.run([suspviz(), "report", str(folder), "--format", fmt], capture_output=True, text=True)


def edited(folder, tmp_path, name, edit):
    """A copy of `folder` whose indexes.parquet is `edit`(its DataFrame), written back with
    the table's own schema and metadata (the scenario stays)."""
    copy = tmp_path / name
    shutil.copytree(folder, copy)
    t = pq.read_table(copy / "indexes.parquet")
    df = edit(t.to_pandas())
    pq.write_table(pa.Table.from_pandas(df, schema=t.schema, preserve_index=False), copy / "indexes.parquet")
    return copy


@pytest.mark.parametrize("plan", ["sweeps", "map", "design", "damage"])
@pytest.mark.parametrize("fmt", list(FILES))
def test_the_rebuilt_report_is_the_runs(folders, plan, fmt):
    folder = folders[plan]
    if plan == "damage":
        assert (folder / "spectra.parquet").exists(), "the damage folder has its load spectra"
    r = report(folder, fmt)
    assert r.returncode == 0, r.stderr
    stored = (folder / FILES[fmt]).read_text()
    if fmt == "json":
        assert json.loads(r.stdout) == json.loads(stored)
    assert r.stdout == stored, f"{plan}: report --format {fmt} is not the run's {FILES[fmt]}"


def test_the_report_files_are_not_what_report_reads(folders, tmp_path):
    """With every report file gone the folder's report is still the run's: it is rebuilt."""
    copy = tmp_path / "no_reports"
    shutil.copytree(folders["sweeps"], copy)
    for f in FILES.values():
        (copy / f).unlink()
    r = report(copy)
    assert r.returncode == 0, r.stderr
    assert r.stdout == (folders["sweeps"] / "report.txt").read_text()


@pytest.mark.parametrize("plan", ["sweeps", "design"])
def test_a_table_written_back_by_pandas_reports_the_same(folders, tmp_path, plan):
    """Read into pandas and written back with pandas' own types, the table's metadata kept:
    the names come back as dictionaries with narrower keys, a column of nulls only (a
    design's sweep_axle) as a dictionary of no type. The report is the run's, byte for byte.
    Plain `to_parquet` drops the metadata: refused, naming the way that keeps it."""
    copy = tmp_path / plan
    shutil.copytree(folders[plan], copy)
    f = copy / "indexes.parquet"
    t = pq.read_table(f)
    pd.read_parquet(f).to_parquet(f)
    r = report(copy)
    assert r.returncode == 2 and "suspviz.scenario" in r.stderr and "replace_schema_metadata" in r.stderr, r.stderr
    df = pd.read_parquet(f)
    pq.write_table(pa.Table.from_pandas(df, preserve_index=False).replace_schema_metadata(t.schema.metadata), f)
    types = {f.name: str(f.type) for f in pq.read_schema(copy / "indexes.parquet")}
    assert "int8" in types["stage"], types["stage"]  # suspviz writes int32 keys
    if plan == "design":
        assert types["sweep_axle"] == "null", types["sweep_axle"]
    for fmt, f in FILES.items():
        r = report(copy, fmt)
        assert r.returncode == 0, (fmt, r.stderr)
        assert r.stdout == (folders[plan] / f).read_text(), fmt


@pytest.mark.parametrize("what", ["removed", "garbage", "another_scenario"])
def test_the_folders_scenario_file_is_not_what_report_reads(folders, tmp_path, what):
    """The layout and the scenario come from the table (suspviz.scenario): the folder's
    scenario.toml removed, broken or replaced by another's changes nothing."""
    copy = tmp_path / what
    shutil.copytree(folders["sweeps"], copy)
    if what == "removed":
        (copy / "scenario.toml").unlink()
    elif what == "garbage":
        (copy / "scenario.toml").write_text("name = [\n")
    else:
        shutil.copy(folders["map"] / "scenario.toml", copy / "scenario.toml")
    r = report(copy)
    assert r.returncode == 0, r.stderr
    assert r.stdout == (folders["sweeps"] / "report.txt").read_text()


def test_a_value_edited_in_the_last_sweep_changes_its_choice(folders, tmp_path):
    """The seat's a_w of the last sweep's chosen point made ten times worse: the rebuilt report
    chooses another point of that sweep, and the design it ends with is that point's."""
    folder = folders["sweeps"]
    before = json.loads((folder / "report.json").read_text())
    last = before["stages"][-1]
    ix = pd.read_parquet(folder / "indexes.parquet")
    in_last = (ix.stage == last["stage"]) & (ix.sweep_axle == last["axle"])
    assert in_last.any() and not in_last.all()

    def worse(df):
        at = in_last & df.chosen
        assert at.sum() == 2 * 2 * 2, "a point has a front and a rear row per speed and seed"
        for col in ("seat_weighted_rms_empty_m_s2", "seat_weighted_rms_full_m_s2"):
            df.loc[at, col] = df.loc[at, col] * 10.0
        return df

    copy = edited(folder, tmp_path, "worse_seat", worse)
    r = report(copy, "json")
    assert r.returncode == 0, r.stderr
    after = json.loads(r.stdout)
    assert after["stages"][-1]["chosen_value"] != last["chosen_value"], (after["stages"][-1]["chosen_value"], last["chosen_value"])
    assert after["design"] == after["stages"][-1]["design"] != before["design"]
    assert after["design"]["front"][3] == after["stages"][-1]["chosen_value"]
    for i, (a, b) in enumerate(zip(before["stages"][:-1], after["stages"][:-1])):
        assert a == b, f"stage {i} before the edited one changed"
    text = report(copy).stdout
    assert text != (folder / "report.txt").read_text()


@pytest.mark.parametrize(
    "case",
    [
        "design_column", "ratio_column", "earlier_sweep", "dropped_rows", "extra_point", "null_index",
        "null_seat_vdv", "sweep_axle", "front_rear", "no_column", "no_table",
    ],
)
def test_a_table_that_no_longer_holds_the_plan_is_refused(folders, tmp_path, case):
    folder = folders["sweeps"]
    first = json.loads((folder / "report.json").read_text())["stages"][0]
    first_sweep = lambda df: (df.stage == first["stage"]) & (df.sweep_axle == first["axle"])
    if case == "design_column":
        def edit(df):
            at = first_sweep(df) & (df.point == 1) & (df.axle == first["axle"])
            df.loc[at, "stiffness_n_per_mm"] = df.loc[at, "stiffness_n_per_mm"] + 1.0
            return df
        want = ["stage stiffness", f"({first['axle']} axle) point 1", "stiffness_n_per_mm", "the plan's", "the table was edited"]
    elif case == "earlier_sweep":
        # The first sweep's start point made ten times worse: it chooses another point, so
        # the next sweep's rows are not those of the design it would start from.
        def edit(df):
            at = first_sweep(df) & df.chosen
            for col in ("seat_weighted_rms_empty_m_s2", "seat_weighted_rms_full_m_s2"):
                df.loc[at, col] = df.loc[at, col] * 10.0
            return df
        want = ["indexes.parquet", "the plan's", "a value of an earlier sweep that changes its choice"]
    elif case == "dropped_rows":
        def edit(df):
            drop = df.index[first_sweep(df) & (df.point == 0)][:1]
            return df.drop(drop)
        want = ["point 0 has 7 rows, expected 8", "was the table edited"]
    elif case == "null_index":
        def edit(df):
            at = df.index[first_sweep(df) & (df.point == 2) & ~df.diverged][:1]
            df.loc[at, "index3"] = None
            return df
        want = ["point 2", "index3 is null in a run that did not diverge"]
    elif case == "ratio_column":
        def edit(df):
            at = df.index[first_sweep(df) & (df.point == 1)][:1]
            df.loc[at, "ratio"] = 2.0
            return df
        want = ["point 1", "ratio is 2, the plan's 1"]
    elif case == "null_seat_vdv":
        def edit(df):
            at = df.index[first_sweep(df) & (df.point == 3) & ~df.diverged][:2]
            df.loc[at, "seat_vdv_full_m_s175"] = None
            return df
        want = ["point 3", "seat_vdv_full_m_s175 is null in a run that did not diverge"]
    elif case == "sweep_axle":
        def edit(df):
            at = df.index[first_sweep(df) & (df.point == 3)][:1]
            df.loc[at, "sweep_axle"] = None
            return df
        want = ["record ", "stiffness point 3", "sweep_axle is null, where a sweep's rows name the axle it varies"]
    elif case == "front_rear":
        def edit(df):
            at = df.index[first_sweep(df) & (df.point == 1) & (df.axle == "front")][:1]
            df.loc[at, "cg_rms_acceleration_full_m_s2"] = df.loc[at, "cg_rms_acceleration_full_m_s2"] * 2.0
            return df
        want = ["point 1", "cg_rms_acceleration_full_m_s2 differs between the front and the rear row"]
    elif case == "extra_point":
        def edit(df):
            extra = df[first_sweep(df) & (df.point == 0)].copy()
            extra["point"] = 99
            return pd.concat([df, extra], ignore_index=True)
        want = ["point 99", "which the scenario does not run"]
    else:
        edit = None
    if edit is not None:
        copy = edited(folder, tmp_path, case, edit)
    else:
        copy = tmp_path / case
        shutil.copytree(folder, copy)
        if case == "no_column":
            t = pq.read_table(copy / "indexes.parquet")
            pq.write_table(t.drop_columns(["index3"]).replace_schema_metadata(t.schema.metadata), copy / "indexes.parquet")
            want = ["indexes.parquet", "no column index3"]
        else:
            (copy / "indexes.parquet").unlink()
            want = ["indexes.parquet", "cannot open"]
    r = report(copy)
    assert r.returncode == 2, (case, r.returncode, r.stderr)
    assert r.stdout == ""
    for w in want:
        assert w in r.stderr, (case, w, r.stderr)
