"""Sharded maps with the real clients: the merged folder of a job array against the unsharded
run's (pyarrow for the tables, the Rerun SDK for both .rrd), on a real Slurm when one is up
(scripts/slurm-local starts one), else, loudly, 4 processes with Slurm's variables; the
shards' tables read before any merge; the Kubernetes manifest's fields."""

import os
import shutil
import subprocess
import sys
import time
import warnings
from collections import defaultdict
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest
import yaml
from rerun.experimental import RrdReader

from conftest import CORNER

ROOT = Path(__file__).resolve().parents[2]
SLURM = ROOT / "deploy" / "slurm"
K8S = ROOT / "deploy" / "k8s" / "map-job.yaml"

SCENARIO = """name = "shard_py"
""" + CORNER + """
[road]
kind = "random"
grade = "D"
duration_s = 3.0

[run]
speeds_kmh = [20.0, 40.0]
seeds = [1, 2]

[map]
x = "stiffness"
y = "damping"
x_coefficients = { from = 0.5, to = 1.5, step = 0.25 }
y_coefficients = { from = 0.5, to = 1.5, step = 0.25 }
ratio = 1.5
feasible_share = 0.5
"""

ARRAY_VARS = [
    "SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_TASK_MIN", "SLURM_ARRAY_TASK_STEP",
    "JOB_COMPLETION_INDEX", "AWS_BATCH_JOB_ARRAY_INDEX", "AWS_BATCH_JOB_ARRAY_SIZE",
]


def clean_env(**extra):
    env = {k: v for k, v in os.environ.items() if k not in ARRAY_VARS}
    env.update(extra)
    return env


def suspviz(*args, cwd=None, env=None):
    r = subprocess.run(["suspviz", *map(str, args)], cwd=cwd, env=env or clean_env(), capture_output=True, text=True)
    assert r.returncode == 0, f"suspviz {args}: {r.stderr}"
    return r.stdout


def rows(path: Path):
    """entity path -> sorted list of (static, index values, component, value) as text: the
    recording's content, whatever the chunking and order (NaN equals NaN, as text)."""
    out = defaultdict(list)
    for ch in RrdReader(str(path)).stream():
        b = ch.to_record_batch()
        names = b.schema.names
        index = [n for n, f in zip(names, b.schema) if (f.metadata or {}).get(b"rerun:kind") == b"index"]
        data = [n for n, f in zip(names, b.schema) if (f.metadata or {}).get(b"rerun:kind") == b"data"]
        cols = {n: b.column(n).to_pylist() for n in index + data}
        for i in range(b.num_rows):
            key = tuple(repr(cols[n][i]) for n in index)
            for n in data:
                # The recording's start time is the moment it was made, in any two runs.
                if cols[n][i] is not None and n != "RecordingInfo:start_time":
                    out[ch.entity_path].append(repr((ch.is_static, key, n, cols[n][i])))
    return {k: sorted(v) for k, v in out.items()}


def assert_same_recording(a: Path, b: Path):
    ra, rb = rows(a), rows(b)
    assert sorted(ra) == sorted(rb), f"{a.name}: entities differ: {set(ra) ^ set(rb)}"
    for entity in ra:
        assert ra[entity] == rb[entity], f"{a.name}: {entity} differs"
    assert sum(len(v) for v in ra.values()) > 100, f"{a.name} is nearly empty"


def assert_same_folder(whole: Path, merged: Path):
    for t in ["indexes.parquet", "frequency.parquet", "timeseries.parquet"]:
        x, y = pq.read_table(whole / t), pq.read_table(merged / t)
        assert x.schema.equals(y.schema, check_metadata=True), t
        assert x.num_rows == y.num_rows > 0, t
        for name in x.column_names:
            assert x.column(name).equals(y.column(name)), f"{t}: column {name} differs"
    for f in ["sweeps.rrd", "timeseries.rrd"]:
        assert_same_recording(whole / f, merged / f)
    assert (whole / "scenario.toml").read_bytes() == (merged / "scenario.toml").read_bytes()


def slurm_up() -> bool:
    if not shutil.which("sbatch") or not shutil.which("sinfo"):
        return False
    r = subprocess.run(["sinfo", "-h", "-o", "%t"], capture_output=True, text=True)
    return r.returncode == 0 and any(s in r.stdout for s in ("idle", "mix", "alloc"))


def wait_for_jobs(ids, timeout_s=300):
    end = time.time() + timeout_s
    while time.time() < end:
        r = subprocess.run(["squeue", "-h", "-j", ",".join(ids)], capture_output=True, text=True)
        if r.returncode == 0 and not r.stdout.strip():
            return
        time.sleep(1)
    pytest.fail(f"Slurm jobs {ids} still queued after {timeout_s} s: {r.stdout}")


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    d = tmp_path_factory.mktemp("shard")
    scen = d / "shard_py.toml"
    scen.write_text(SCENARIO)
    suspviz("run", scen, "--out", d / "whole", "--quiet")
    return d, scen


def test_slurm_array_job_then_merge_equals_the_unsharded_run(study):
    """deploy/slurm/submit.sh: a 4-task array job, then the merge after it (afterok)."""
    d, scen = study
    work = d / "slurm"
    work.mkdir()
    if slurm_up():
        out = subprocess.run([str(SLURM / "submit.sh"), str(scen), "4", "rec"], cwd=work, env=clean_env(), capture_output=True, text=True)
        assert out.returncode == 0, out.stderr
        ids = out.stdout.split()
        assert len(ids) == 2, out.stdout
        wait_for_jobs(ids)
        logs = {p.name: p.read_text() for p in work.glob("slurm-*.out")}
        assert len(logs) == 5, f"expected 4 shard logs and a merge log: {sorted(logs)}"
        merged = work / "rec" / "shard_py"
        assert (merged / "indexes.parquet").is_file(), f"the merge job wrote nothing: {logs}"
        merge_log = next(v for k, v in logs.items() if "merge" in k)
        assert "merged 4 shards" in merge_log, merge_log
    else:
        msg = ("NO SLURM CLUSTER IS UP (scripts/slurm-local could not start one): the array job was NOT "
               "submitted; running deploy/slurm/map.sbatch as 4 processes with Slurm's variables instead")
        print(f"\n*** {msg} ***", file=sys.stderr)
        warnings.warn(msg)
        if os.environ.get("SUSPVIZ_REQUIRE_SLURM") == "1":
            pytest.fail("SUSPVIZ_REQUIRE_SLURM=1 but no Slurm cluster is up")
        for i in range(4):
            env = clean_env(SCENARIO=str(scen), OUT="rec", SLURM_ARRAY_TASK_ID=str(10 + i), SLURM_ARRAY_TASK_MIN="10",
                            SLURM_ARRAY_TASK_COUNT="4")
            r = subprocess.run(["bash", str(SLURM / "map.sbatch")], cwd=work, env=env, capture_output=True, text=True)
            assert r.returncode == 0, r.stderr
        merged = work / "rec" / "shard_py"
        r = subprocess.run(["bash", str(SLURM / "merge.sbatch")], cwd=work, env=clean_env(RECORDING=str(merged)), capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in (merged / "shards").iterdir()) == [f"{i}-of-4" for i in range(4)]
    assert_same_folder(d / "whole" / "shard_py", merged)


def test_shard_tables_read_before_the_merge(study):
    """OUT/NAME/shards/*/indexes.parquet is one dataset: every cell once, its indexes exact."""
    d, scen = study
    for i in range(3):
        suspviz("run", scen, "--out", d / "early", "--quiet", "--shard", f"{i}/3")
    import pyarrow.dataset as ds
    files = sorted(str(p) for p in (d / "early" / "shard_py").glob("shards/*/indexes.parquet"))
    assert len(files) == 3
    shards = ds.dataset(files, format="parquet").to_table()
    shards_df = shards.to_pandas().sort_values(["point", "speed_kmh", "seed"]).reset_index(drop=True)
    whole = pq.read_table(d / "whole" / "shard_py" / "indexes.parquet").to_pandas().sort_values(["point", "speed_kmh", "seed"]).reset_index(drop=True)
    assert len(shards_df) == len(whole) > 0
    for c in ["point", "speed_kmh", "seed", "coefficient", "y_coefficient", "stiffness_n_per_mm", "feasible", "start"] + [f"index{k}" for k in range(1, 8)]:
        assert (shards_df[c].astype(object).values == whole[c].astype(object).values).all(), c
    # The whole-map columns are not known in a shard.
    assert not shards_df["chosen"].any() and shards_df["objective"].isna().all()
    # ... and held as nulls, never as NaN values in the files.
    for name in ("objective", "seed_share"):
        col = shards.column(name)
        assert col.null_count == len(col), name
        assert not any(v != v for v in col.to_pylist() if v is not None), name


def test_kubernetes_manifest_is_an_indexed_job_on_a_shared_volume():
    docs = [d for d in yaml.safe_load_all(K8S.read_text()) if d]
    by_name = {d["metadata"]["name"]: d for d in docs}
    pvc = next(d for d in docs if d["kind"] == "PersistentVolumeClaim")
    assert "ReadWriteMany" in pvc["spec"]["accessModes"]
    jobs = [d for d in docs if d["kind"] == "Job"]
    assert len(jobs) == 2 and all(j["apiVersion"] == "batch/v1" for j in jobs)
    shard = next(j for j in jobs if j["spec"].get("completionMode") == "Indexed")
    spec = shard["spec"]
    n = spec["completions"]
    assert n >= 2 and 1 <= spec["parallelism"] <= n
    pod = spec["template"]["spec"]
    assert pod["restartPolicy"] == "Never"
    (c,) = pod["containers"]
    cmd = c["command"]
    assert cmd[:2] == ["suspviz", "run"] and cmd[cmd.index("--shard-count") + 1] == str(n)
    env = {e["name"]: e for e in c["env"]}
    assert env["JOB_COMPLETION_INDEX"]["valueFrom"]["fieldRef"]["fieldPath"] == "metadata.annotations['batch.kubernetes.io/job-completion-index']"
    out = cmd[cmd.index("--out") + 1]
    mounts = {m["name"]: m["mountPath"] for m in c["volumeMounts"]}
    claim = {v["name"]: v["persistentVolumeClaim"]["claimName"] for v in pod["volumes"] if "persistentVolumeClaim" in v}
    data = next(name for name, path in mounts.items() if out.startswith(path + "/"))
    assert claim[data] == pvc["metadata"]["name"]
    scenario_file = cmd[2]
    assert any(scenario_file.startswith(path + "/") for path in mounts.values())
    # The merge: the same claim, the recording folder under --out, waiting for all n shards.
    merge = next(j for j in jobs if j is not shard)
    mpod = merge["spec"]["template"]["spec"]
    (mc,) = mpod["containers"]
    menv = {e["name"]: e.get("value") for e in mc["env"]}
    assert "suspviz merge" in " ".join(mc["command"]) and menv["RECORDING"].startswith(out + "/")
    assert {v["persistentVolumeClaim"]["claimName"] for v in mpod["volumes"]} == {pvc["metadata"]["name"]}
    (wait,) = mpod["initContainers"]
    wenv = {e["name"]: e.get("value") for e in wait["env"]}
    assert wenv["SHARDS"] == str(n) and wenv["RECORDING"] == menv["RECORDING"]
    # The recording folder is the scenario's name under --out: the shipped map study's.
    name = next(line.split('"')[1] for line in (ROOT / "scenarios" / "map_study.toml").read_text().splitlines() if line.startswith("name"))
    assert menv["RECORDING"] == f"{out}/{name}"
    assert by_name  # every document is named


@pytest.mark.parametrize("value", [float("nan"), float("inf")])
def test_a_shard_table_edited_to_hold_a_non_finite_value_is_refused(study, tmp_path, value):
    """suspviz writes no NaN or inf; a shard's table that holds one was edited, and the merge
    refuses it (exit 2), naming the file, the record and the column, and writes nothing."""
    d, scen = study
    out = tmp_path / "edited"
    for i in range(3):
        suspviz("run", scen, "--out", out, "--quiet", "--timeseries", "none", "--shard", f"{i}/3")
    runs = out / "shard_py" / "shards" / "1-of-3" / "runs.parquet"
    t = pq.read_table(runs)
    col = t.column("rms_sprung_acceleration_m_s2").to_pylist()
    col[3] = value
    i = t.schema.get_field_index("rms_sprung_acceleration_m_s2")
    t = t.set_column(i, t.schema.field(i), pa.array(col, type=pa.float64()))
    pq.write_table(t, runs)
    assert b"suspviz.scenario" in pq.read_schema(runs).metadata
    r = subprocess.run(["suspviz", "merge", str(out / "shard_py")], env=clean_env(), capture_output=True, text=True)
    assert r.returncode == 2, r.stderr
    for w in ("runs.parquet", "record 4", "rms_sprung_acceleration_m_s2", "not a finite number"):
        assert w in r.stderr, (w, r.stderr)
    assert not (out / "shard_py" / "indexes.parquet").exists()


def test_a_copy_of_a_shard_under_another_name_is_refused(study, tmp_path):
    """`00-of-3` beside `0-of-3` is a copy, not a shard: the merge names it and writes nothing."""
    d, scen = study
    out = tmp_path / "copied"
    for i in range(3):
        suspviz("run", scen, "--out", out, "--quiet", "--timeseries", "none", "--shard", f"{i}/3")
    shards = out / "shard_py" / "shards"
    shutil.copytree(shards / "0-of-3", shards / "00-of-3")
    r = subprocess.run(["suspviz", "merge", str(out / "shard_py")], env=clean_env(), capture_output=True, text=True)
    assert r.returncode == 2, r.stderr
    assert "00-of-3" in r.stderr and "not a shard folder" in r.stderr, r.stderr
    assert not (out / "shard_py" / "indexes.parquet").exists()
