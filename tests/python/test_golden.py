"""The values suspviz writes do not change by accident.

For every shipped scenario, `indexes.parquet` and `frequency.parquet` must hold the
recorded columns, in the recorded order, with the same values, and `report --format json`
must hold the same values, as the recorded fingerprints in tests/golden/ (first written by
suspviz 0.2.0). A column's fingerprint is a SHA-256 over its values exactly as pyarrow reads
them (floats by their bits, nulls marked), so one changed bit in one row fails the test; the
report is compared key by key, each recorded value exactly.

New report keys may be added anywhere. New columns may be added, but only after the recorded ones (a table grows at its end; a
reader that selects by name or position sees exactly what it saw before). They are not
checked against the recorded fingerprint of an older scenario: the scenario's own newer
fingerprint, which records them, checks them.

Fingerprints of scenarios that have none yet are written with

    python tests/python/test_golden.py --write            # needs suspviz on PATH
    python tests/python/test_golden.py --write NAME ...   # rewrite these (after a deliberate change)

and a commit that rewrites one says why the numbers moved.
"""

import hashlib
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

ROOT = Path(__file__).resolve().parents[2]
GOLDEN = ROOT / "tests" / "golden"
SCENARIOS = sorted(p.stem for p in (ROOT / "scenarios").glob("*.toml"))
TABLES = ["indexes", "frequency"]


def _exe() -> str:
    import shutil

    exe = shutil.which("suspviz")
    assert exe, "suspviz is not on PATH (the test script puts the release build there)"
    return exe


def column_digest(col: pa.ChunkedArray) -> str:
    h = hashlib.sha256()
    h.update(str(col.type).encode())
    for chunk in col.chunks:
        if pa.types.is_dictionary(chunk.type):
            chunk = chunk.cast(chunk.type.value_type)
        for v in chunk.to_pylist():
            if v is None:
                h.update(b"\x00null")
            elif isinstance(v, float):
                h.update(b"f" + __import__("struct").pack("<d", v))
            else:
                h.update(b"v" + repr(v).encode())
    return h.hexdigest()


def fingerprint(folder: Path) -> dict:
    out = {}
    for t in TABLES:
        table = pq.read_table(folder / f"{t}.parquet")
        out[t] = {"rows": table.num_rows, "columns": {name: column_digest(table.column(name)) for name in table.column_names}}
    return out


def run(name: str, tmp: Path, isa: str | None = None) -> tuple[dict, str]:
    env = None if isa is None else {**__import__("os").environ, "SUSPVIZ_ISA": isa}
    subprocess.run([_exe(), "run", str(ROOT / "scenarios" / f"{name}.toml"), "--out", str(tmp), "--quiet", "--timeseries", "none"], check=True, env=env)
    folder = tmp / name
    report = subprocess.run([_exe(), "report", str(folder), "--format", "json"], check=True, capture_output=True, text=True).stdout
    return fingerprint(folder), report


@pytest.mark.parametrize("name", SCENARIOS)
def test_tables_and_report_are_unchanged(name, tmp_path):
    assert_golden(name, tmp_path, None)


ISAS = ["avx512", "avx2", "neon", "scalar"]


def isa_supported(isa: str) -> bool:
    """Whether this CPU runs the kernel's `isa` path: suspviz refuses one it cannot run with
    exit code 2 and says so."""
    r = subprocess.run([_exe(), "schema"], env={**__import__("os").environ, "SUSPVIZ_ISA": isa}, capture_output=True, text=True)
    if r.returncode == 0:
        return True
    assert r.returncode == 2 and "this CPU cannot run" in r.stderr, r.stderr
    return False


# The paper's kernel on random, pulse and hybrid roads, and the corner kernel with every
# element (stops, lift-off, blow-off damper, levelled spring), and the two-axle kernel with its
# seat, alone and in the truck's sweeps (several roads' runs packed into one batch): each path
# against the same recorded fingerprints. The scalar path fuses its multiply-adds in
# software, so it is slow: it runs the smaller scenarios.
PATH_SCENARIOS = ["c_grade", "pothole", "truck_limits", "air_spring", "hybrid_ad", "truck_two_axle_design", "truck_two_axle"]
SCALAR_SKIPS = {"hybrid_ad", "truck_two_axle"}


@pytest.mark.parametrize("isa", ISAS)
@pytest.mark.parametrize("name", PATH_SCENARIOS)
def test_every_instruction_set_path_gives_the_recorded_bits(isa, name, tmp_path):
    if not isa_supported(isa):
        pytest.skip(f"*** this CPU has no {isa} path: not compared ***")
    if isa == "scalar" and name in SCALAR_SKIPS:
        pytest.skip("the scalar path runs the smaller scenarios (software FMA is slow)")
    assert_golden(name, tmp_path, isa)


def test_this_cpu_compares_at_least_two_paths():
    have = [i for i in ISAS if isa_supported(i)]
    assert "scalar" in have and len(have) >= 2, f"only {have}: the paths are not compared"
    print(f"instruction-set paths compared: {have}")


def test_an_unknown_path_is_refused_by_name():
    r = subprocess.run([_exe(), "schema"], env={**__import__("os").environ, "SUSPVIZ_ISA": "sse9"}, capture_output=True, text=True)
    assert r.returncode == 2 and 'SUSPVIZ_ISA="sse9"' in r.stderr and "avx2" in r.stderr, r.stderr


def assert_golden(name: str, tmp_path: Path, isa: str | None):
    golden_fp = GOLDEN / f"{name}.tables.json"
    golden_report = GOLDEN / f"{name}.report.json"
    assert golden_fp.exists() and golden_report.exists(), f"no recorded fingerprint for scenarios/{name}.toml: write it with --write"
    fp, report = run(name, tmp_path, isa)
    want = json.loads(golden_fp.read_text())
    for t in TABLES:
        assert fp[t]["rows"] == want[t]["rows"], f"{t}.parquet: {fp[t]['rows']} rows, recorded {want[t]['rows']}"
        recorded, now = list(want[t]["columns"]), list(fp[t]["columns"])
        assert now[: len(recorded)] == recorded, f"{t}.parquet: the recorded columns changed (new ones may only follow them)"
        changed = [c for c in recorded if fp[t]["columns"][c] != want[t]["columns"][c]]
        assert not changed, f"{t}.parquet of {name}: values changed in {changed}"
    assert_recorded(json.loads(golden_report.read_text()), json.loads(report), f"report --format json of {name}")


def assert_recorded(want, got, where: str):
    """Every recorded key of the report holds the recorded value; new keys may be added (as
    new columns may), values compare exactly (JSON numbers read back as the same floats)."""
    if isinstance(want, dict):
        assert isinstance(got, dict), f"{where}: was an object"
        missing = [k for k in want if k not in got]
        assert not missing, f"{where}: keys {missing} are gone"
        for k in want:
            assert_recorded(want[k], got[k], f"{where}.{k}")
    elif isinstance(want, list):
        assert isinstance(got, list) and len(got) == len(want), f"{where}: was a list of {len(want)}"
        for i, (w, g) in enumerate(zip(want, got)):
            assert_recorded(w, g, f"{where}[{i}]")
    else:
        assert type(got) is type(want) and got == want, f"{where}: {got!r}, recorded {want!r}"


def test_the_report_comparison_sees_a_changed_value_and_allows_a_new_key():
    assert_recorded({"a": [1.5, {"b": "x"}]}, {"a": [1.5, {"b": "x", "new": 2}], "c": 1}, "r")
    for changed in ({"a": [1.5000000000000002, {"b": "x"}]}, {"a": [1.5, {"b": "y"}]}, {"a": [1.5]}, {"a": [1.5, {}]}):
        with pytest.raises(AssertionError):
            assert_recorded({"a": [1.5, {"b": "x"}]}, changed, "r")


def test_the_fingerprint_sees_one_bit():
    a = pa.chunked_array([pa.array([1.0, 2.0, None])])
    b = pa.chunked_array([pa.array([1.0, float.fromhex("0x1.0000000000001p+1"), None])])
    c = pa.chunked_array([pa.array([1.0, 2.0, 0.0])])
    assert column_digest(a) != column_digest(b)
    assert column_digest(a) != column_digest(c)


if __name__ == "__main__" and "--write" in sys.argv:
    GOLDEN.mkdir(parents=True, exist_ok=True)
    named = [a for a in sys.argv[1:] if a != "--write"]
    unknown = [n for n in named if n not in SCENARIOS]
    assert not unknown, f"no such scenario: {unknown}"
    missing = [n for n in SCENARIOS if not (GOLDEN / f"{n}.tables.json").exists()]
    for name in named or missing:
        with tempfile.TemporaryDirectory() as d:
            fp, report = run(name, Path(d))
        (GOLDEN / f"{name}.tables.json").write_text(json.dumps(fp, indent=1) + "\n")
        (GOLDEN / f"{name}.report.json").write_text(report)
        print(f"wrote tests/golden/{name}.*")
