"""suspviz's rainflow counter against the `rainflow` package from PyPI (ASTM E1049-85 §5.4.4),
on random series written as CSV and Parquet and counted by `suspviz rainflow`; and a recorded
time series of a real run counted both ways."""

import json
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import rainflow

from conftest import suspviz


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
        ("t,f\n0,1\n1,nan\n", ["--column", "f"], ["x.csv:3", "f", "nan"]),
        ("t,f\n0,1\n1,2\n", ["--column", "g"], ["x.csv", "no column \"g\"", "t, f"]),
        ("t,f\n0,1\n1\n", ["--column", "f"], ["x.csv:3", "1 fields"]),
        ("t,f\n0,1\n1,2\n", ["--column", "f", "--exponent", "-1"], ["--exponent", "-1"]),
        ("t,f\n0,1\n1,2\n", ["--column", "f", "--where", "t"], ["--where", "COLUMN=VALUE"]),
        ("t,f\n0,1\n1,2\n", ["--column", "f", "--where", "t=7"], ["no rows where t=7"]),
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


def test_a_null_in_parquet_names_its_record(tmp_path):
    f = tmp_path / "n.parquet"
    pd.DataFrame({"f": [1.0, 2.0, None, 4.0]}).to_parquet(f)
    p = subprocess.run([suspviz(), "rainflow", str(f), "--column", "f"], capture_output=True, text=True)
    assert p.returncode == 2
    assert "record 2" in p.stderr and "f = null" in p.stderr, p.stderr
