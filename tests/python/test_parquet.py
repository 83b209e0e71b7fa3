"""The Parquet tables as a pandas user reads them, against `suspviz report --format json`."""

import json
import math

import pandas as pd
import pyarrow.parquet as pq
import pytest

from conftest import report_json

INDEX_COLS = {
    "stage": "category", "point": "int32", "coefficient": "float64", "stiffness_n_per_mm": "float64",
    "tension_damping_ns_per_mm": "float64", "compression_damping_ns_per_mm": "float64", "ratio": "float64",
    "speed_kmh": "float64", "seed": "int64", **{f"index{i}": "float64" for i in range(1, 8)},
    "feasible": "bool", "point_feasible": "bool", "start": "bool", "chosen": "bool", "diverged": "bool",
    "peak_sprung_acceleration_empty_m_s2": "float64", "time_off_ground_empty_s": "float64",
    "weighted_rms_empty_m_s2": "float64", "vdv_full_m_s175": "float64", "crest_factor_full": "float64",
}
TS_COLS = {
    "stage": "category", "point": "int32", "speed_kmh": "float64", "seed": "int64", "load": "category",
    "t_s": "float64", "road_mm": "float64", "sprung_displacement_mm": "float64", "unsprung_displacement_mm": "float64",
    "sprung_acceleration_m_s2": "float64", "suspension_deformation_mm": "float64", "tire_load_coefficient": "float64",
}
FREQ_COLS = {
    "stage": "category", "point": "int32", "load": "category", "partial_frequency_hz": "float64",
    "partial_damping_ratio": "float64", "body_frequency_hz": "float64", "body_damping_ratio": "float64",
    "body_overdamped": "bool", "wheel_hop_frequency_hz": "float64", "lyapunov_rms_sprung_acceleration_m_s2": "float64",
}
PARAM = {"stiffness": "stiffness_n_per_mm", "ratio": "ratio", "design": "stiffness_n_per_mm"}


def check_columns(df: pd.DataFrame, expected: dict):
    for col, dtype in expected.items():
        assert col in df.columns, f"missing column {col}"
        assert str(df[col].dtype) == dtype, f"{col}: {df[col].dtype}, expected {dtype}"
    assert not any(df[c].dtype == object for c in df.columns), "object columns"


@pytest.mark.parametrize("which", ["c_grade", "two_seeds"])
def test_indexes_table(which, request):
    folder = request.getfixturevalue(which)
    df = pd.read_parquet(folder / "indexes.parquet")
    check_columns(df, INDEX_COLS)
    assert set(df["stage"].cat.categories) >= {"stiffness", "damping", "ratio"}
    # Only a map's rows have a y coefficient (tests/python/test_map.py reads them).
    assert df["y_coefficient"].isna().all()
    # The quarter car's one corner is on no named axle: its axle is null on every row.
    assert df["axle"].isna().all()
    # Nor is any sweep an axle's: sweep_axle is the two-axle matching's.
    assert df["sweep_axle"].isna().all()
    # The measured parts' order columns (docs/model.md §8.10): null for the paper's coefficients.
    order = ["damper_scale", "damper_rebound_scale", "damper_compression_scale", "spring_scale"]
    assert df[order].isna().all().all()
    assert not df.drop(columns=[c for c in df.columns if c.startswith("index") or "_empty" in c or "_full" in c or c in ("y_coefficient", "axle", "sweep_axle", *order)]).isna().any().any()
    # Diverged rows, and only those, have null indexes.
    assert (df[[f"index{i}" for i in range(1, 8)]].isna().any(axis=1) == df["diverged"]).all()
    # Every field documents its unit and meaning; the file carries the scenario and version.
    f = pq.read_schema(folder / "indexes.parquet")
    for field in f:
        assert b"unit" in field.metadata and b"description" in field.metadata, field.name
    assert f.field("index5").metadata[b"unit"] == b"mm"
    meta = pq.read_metadata(folder / "indexes.parquet").metadata
    assert b"suspviz.scenario" in meta and b"[vehicle]" in meta[b"suspviz.scenario"]
    assert b"suspviz.version" in meta and b"suspviz.seeds" in meta


@pytest.mark.parametrize("which", ["c_grade", "two_seeds"])
def test_report_json_equals_the_tables(which, request):
    folder = request.getfixturevalue(which)
    df = pd.read_parquet(folder / "indexes.parquet")
    rep = report_json(folder)
    assert rep["stages"], rep
    for st in rep["stages"]:
        rows = df[df["stage"] == st["stage"]]
        pts = rows.drop_duplicates("point").sort_values("point")
        assert len(st["grid"]) == len(pts)
        if st["stage"] in PARAM:
            assert st["grid"] == pytest.approx(list(pts[PARAM[st["stage"]]]), rel=1e-12)
        else:  # damping: geometric mean of tension and compression
            gm = (pts["tension_damping_ns_per_mm"] * pts["compression_damping_ns_per_mm"]) ** 0.5
            assert st["grid"] == pytest.approx(list(gm), rel=1e-12)
        chosen = rows[rows["chosen"]]
        assert chosen["point"].nunique() == 1
        assert st["chosen_point"] == int(chosen["point"].iloc[0])
        for cell in st["chosen_indexes"]:
            r = chosen[(chosen["speed_kmh"] == cell["speed_kmh"]) & (chosen["seed"] == cell["seed"])]
            assert len(r) == 1
            for i in range(1, 8):
                assert cell[f"index{i}"] == r[f"index{i}"].iloc[0]
        # Feasible ranges lie within the grid, their interior grid points are feasible everywhere.
        feas = pts.set_index("point")["point_feasible"]
        for lo, hi in st["feasible_ranges"]:
            assert min(st["grid"]) - 1e-9 <= lo <= hi <= max(st["grid"]) + 1e-9
            inside = [p for p, g in enumerate(st["grid"]) if lo + 1e-9 < g < hi - 1e-9]
            assert all(feas[p] for p in inside)
        assert st["any_feasible"] == bool(feas.any())
        if st["any_feasible"]:
            assert bool(chosen["point_feasible"].iloc[0])
        assert set(st["feasible_ranges_per_seed"]) == {str(s) for s in df["seed"].unique()}
    last = rows[rows["chosen"]].iloc[0]
    d = rep["design"]
    assert d["stiffness_n_per_mm"] == pytest.approx(last["stiffness_n_per_mm"], rel=1e-12)
    assert d["tension_damping_ns_per_mm"] == pytest.approx(last["tension_damping_ns_per_mm"], rel=1e-12)
    assert d["compression_damping_ns_per_mm"] == pytest.approx(last["compression_damping_ns_per_mm"], rel=1e-12)
    assert d["ratio"] == pytest.approx(last["ratio"], rel=1e-12)
    assert rep["initial"]["stiffness_n_per_mm"] == pytest.approx(537.2, abs=0.05)
    assert rep["initial"]["damping_ns_per_mm"] == pytest.approx(39.3, abs=0.05)


def test_timeseries_table(two_seeds):
    df = pd.read_parquet(two_seeds / "timeseries.parquet")
    check_columns(df, TS_COLS)
    # The corner's force columns (docs/model.md §8) are null on the paper's model, never
    # elsewhere; so is the suspension force without [damage] (docs/model.md §11.2).
    corner = ["bump_stop_force_n", "rebound_stop_force_n", "tire_force_n", "suspension_force_n"]
    assert df[corner].isna().all().all()
    assert df["axle"].isna().all()  # the quarter car's one corner
    # The two-axle vehicle's columns are null on the quarter car.
    vehicle = [c for c in df.columns if c.startswith(("pitch_", "seat_"))]
    assert len(vehicle) == 6 and df[vehicle].isna().all().all()
    assert df["sweep_axle"].isna().all()  # the two-axle matching's
    assert not df.drop(columns=["role", "axle", "sweep_axle", *corner, *vehicle]).isna().any().any()
    assert set(df["load"].cat.categories) == {"empty", "full"}
    idx = pd.read_parquet(two_seeds / "indexes.parquet")
    # --timeseries all: every run (point x speed x seed x load) is there, each with the same samples.
    runs = df.groupby(["stage", "point", "speed_kmh", "seed", "load"], observed=True).size()
    assert len(runs) == 2 * len(idx)
    assert runs.nunique() == 1
    assert runs.iloc[0] == round(12.0 / 0.001 / 20)
    # Static deformation offset: at rest the deformation is -m g / k (the road starts flat).
    first = df[df["t_s"] == df["t_s"].min()]
    assert (first["suspension_deformation_mm"] < 0).all()


def test_frequency_table(c_grade):
    df = pd.read_parquet(c_grade / "frequency.parquet")
    check_columns(df, FREQ_COLS)
    idx = pd.read_parquet(c_grade / "indexes.parquet")
    assert len(df) == 2 * len(idx)  # per point x load x speed (one seed)
    assert not df.isna().any().any()  # a random road: Lyapunov estimates everywhere
    # Partial frequency sqrt(k/m)/2pi, empty.
    r = df[(df["stage"] == "stiffness") & (df["load"] == "empty")].iloc[0]
    assert r["partial_frequency_hz"] == pytest.approx(math.sqrt(r["stiffness_n_per_mm"] * 1e3 / 1500.0) / (2 * math.pi), rel=1e-12)
    # Modes are named by eigenvector (docs/model.md §2.2): where both oscillate the body is the
    # lower; an overdamped pair may lie either side.
    both = ~df["body_overdamped"] & ~df["wheel_hop_overdamped"]
    assert both.any() and (df[both]["body_frequency_hz"] < df[both]["wheel_hop_frequency_hz"]).all()


@pytest.mark.parametrize("table", ["indexes", "frequency", "timeseries"])
def test_metadata_is_where_arrow_readers_look(table, two_seeds):
    """The scenario, seeds and version are on the Arrow schema, not only in the footer."""
    f = two_seeds / f"{table}.parquet"
    footer = pq.read_metadata(f).metadata
    for meta in (pq.read_schema(f).metadata, pq.read_table(f).schema.metadata):
        assert meta is not None, f"{table}.parquet: the Arrow schema carries no metadata"
        for key in (b"suspviz.scenario", b"suspviz.seeds", b"suspviz.version", b"suspviz.scenario_name"):
            assert meta.get(key) == footer[key], f"{table}.parquet: {key} differs between the schema and the footer"
    assert b"[vehicle]" in meta[b"suspviz.scenario"]
    assert json.loads(meta[b"suspviz.seeds"]) == [1, 2]


def test_an_edited_stored_scenario_is_placed_in_the_table_not_in_the_folders_file(c_grade, tmp_path):
    """`report` and `replay --verify` read the scenario from indexes.parquet's metadata. Where
    that text no longer validates, the error names the table and the line in that text: the
    folder's scenario.toml, which still holds the valid text or is gone, was not read."""
    import shutil
    import subprocess

    from conftest import suspviz

    folder = tmp_path / "edited"
    shutil.copytree(c_grade, folder)
    table = pq.read_table(folder / "indexes.parquet")
    meta = dict(table.schema.metadata)
    text = meta[b"suspviz.scenario"].decode()
    line = next(i for i, l in enumerate(text.splitlines(), 1) if l.startswith("name"))
    meta[b"suspviz.scenario"] = text.replace('name = "c_grade"', "name = 5").encode()
    pq.write_table(table.replace_schema_metadata(meta), folder / "indexes.parquet")
    for remove in (False, True):
        if remove:
            (folder / "scenario.toml").unlink()
        for cmd in (["report", str(folder)], ["replay", "--verify", str(folder)]):
            r = subprocess.run([suspviz(), *cmd], capture_output=True, text=True)
            assert r.returncode == 2, (cmd, r.stderr)
            err = r.stderr.strip()
            assert err.startswith(f"error: {folder / 'indexes.parquet'}: the scenario stored in it (suspviz.scenario)"), err
            assert f"at line {line}, column 8: name: invalid type: integer `5`" in err, err
            assert "scenario.toml" not in err, err
            assert "panicked" not in r.stderr


def test_an_absurd_index_keeps_the_reports_readable(c_grade, tmp_path):
    """An index of 1e300 (an edited table; no design gives it) prints in scientific notation in
    every report format instead of as its 301 digits: every line stays readable."""
    import shutil
    import subprocess

    import numpy as np
    import pyarrow as pa

    from conftest import suspviz

    folder = tmp_path / "absurd"
    shutil.copytree(c_grade, folder)
    table = pq.read_table(folder / "indexes.parquet")
    meta = table.schema.metadata
    for col in ("index1", "index5"):
        i = table.schema.get_field_index(col)
        table = table.set_column(i, table.schema.field(col), pa.array(np.full(table.num_rows, 1e300)))
    pq.write_table(table.replace_schema_metadata(meta), folder / "indexes.parquet")
    for fmt in ("table", "markdown", "html"):
        r = subprocess.run([suspviz(), "report", str(folder), "--format", fmt], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        assert "1" + "0" * 100 not in r.stdout, fmt
        if fmt != "html":
            assert "1.0000e300" in r.stdout and "1.00e300" in r.stdout, fmt


def test_a_table_written_back_by_pandas_reads_as_written_not_a_panic(c_grade, tmp_path):
    """`pd.read_parquet` then `to_parquet` writes the quarter car's all-null `axle` and
    `sweep_axle` categoricals back as dictionaries of no type, on which the Parquet reader
    would panic, and its names as dictionaries of large strings. `report` and `replay
    --verify` read such a table as the one written (the same report, every row agreeing);
    `rainflow` asked to filter on such a column refuses it with exit 2, naming the file and
    the column."""
    import shutil
    import subprocess

    import pyarrow as pa

    from conftest import suspviz

    folder = tmp_path / "pandas"
    shutil.copytree(c_grade, folder)
    for name in ("indexes", "timeseries"):
        f = folder / f"{name}.parquet"
        metadata = pq.read_schema(f).metadata
        df = pd.read_parquet(f)
        assert df["axle"].isna().all()
        # pandas' own types, the table's metadata kept (plain to_parquet drops it).
        pq.write_table(pa.Table.from_pandas(df, preserve_index=False).replace_schema_metadata(metadata), f)
        assert str(pq.read_schema(folder / f"{name}.parquet").field("axle").type) == "null"
    same = subprocess.run([suspviz(), "report", str(folder)], capture_output=True, text=True)
    assert same.returncode == 0, same.stderr
    assert same.stdout == subprocess.run([suspviz(), "report", str(c_grade)], check=True, capture_output=True, text=True).stdout
    verified = subprocess.run([suspviz(), "replay", "--verify", str(folder)], capture_output=True, text=True)
    assert verified.returncode == 0, verified.stderr
    runs = [
        ["rainflow", str(folder / "timeseries.parquet"), "--column", "suspension_deformation_mm", "--where", "axle=front"],
    ]
    for cmd in runs:
        r = subprocess.run([suspviz(), *cmd], capture_output=True, text=True)
        assert r.returncode == 2, (cmd, r.returncode, r.stderr)
        assert "panicked" not in r.stderr, r.stderr
        assert "parquet" in r.stderr and "axle" in r.stderr and "categorical column of nulls only" in r.stderr, (cmd, r.stderr)
    # Counting another column of the same file needs no such column, and works.
    ok = subprocess.run([suspviz(), "rainflow", str(folder / "timeseries.parquet"), "--column", "suspension_deformation_mm"], capture_output=True, text=True)
    assert ok.returncode == 0, ok.stderr


@pytest.mark.parametrize("column", ["index5", "vdv_full_m_s175", "peak_tire_load_coefficient_empty"])
def test_a_null_in_a_run_that_did_not_diverge_is_refused(c_grade, tmp_path, column):
    """A run that did not diverge has its indexes and figures: one set to null in pandas is
    refused by stage, point, speed, seed and column (exit 2), not read as NaN or 0 into the
    report."""
    import shutil
    import subprocess

    import pyarrow as pa

    from conftest import suspviz

    folder = tmp_path / column
    shutil.copytree(c_grade, folder)
    f = folder / "indexes.parquet"
    t = pq.read_table(f)
    df = t.to_pandas()
    at = df.index[~df.diverged][3]
    df.loc[at, column] = None
    pq.write_table(pa.Table.from_pandas(df, schema=t.schema, preserve_index=False), f)
    r = subprocess.run([suspviz(), "report", str(folder)], capture_output=True, text=True)
    assert r.returncode == 2, (r.returncode, r.stderr)
    row = df.loc[at]
    for w in [f"stage {row.stage} point {row.point}", f"seed {row.seed}", f"{column} is null in a run that did not diverge"]:
        assert w in r.stderr, (w, r.stderr)
