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
    ["design_column", "earlier_sweep", "dropped_rows", "extra_point", "no_column", "no_table"],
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
        want = ["stage stiffness", f"({first['axle']} axle) point 1", "stiffness_n_per_mm", "the plan's", "was the table edited"]
    elif case == "earlier_sweep":
        # The first sweep's start point made ten times worse: it chooses another point, so
        # the next sweep's rows are not those of the design it would start from.
        def edit(df):
            at = first_sweep(df) & df.chosen
            for col in ("seat_weighted_rms_empty_m_s2", "seat_weighted_rms_full_m_s2"):
                df.loc[at, col] = df.loc[at, col] * 10.0
            return df
        want = ["indexes.parquet", "the plan's", "was the table edited"]
    elif case == "dropped_rows":
        def edit(df):
            drop = df.index[first_sweep(df) & (df.point == 0)][:1]
            return df.drop(drop)
        want = ["point 0 has 7 rows, expected 8", "was the table edited"]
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
