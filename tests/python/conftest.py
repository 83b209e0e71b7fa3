"""Shared fixtures: run the real `suspviz` binary on small scenarios into a temporary folder."""

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def suspviz() -> str:
    exe = shutil.which("suspviz")
    assert exe, "suspviz is not on PATH (the test script puts the release build there)"
    return exe


def run_scenario(tmp: Path, text: str, *extra: str) -> Path:
    scen = tmp / "scenario.toml"
    scen.write_text(text)
    out = tmp / "recordings"
    subprocess.run([suspviz(), "run", str(scen), "--out", str(out), "--quiet", *extra], check=True)
    name = next(line.split("=", 1)[1].strip().strip('"') for line in text.splitlines() if line.startswith("name"))
    return out / name


# The paper's truck corner (docs/model.md §6, with an assumed tire) and its travel limit: the
# head of the small scenarios of several suites.
CORNER = """
[vehicle]
sprung_mass_empty_kg = 1500.0
sprung_mass_full_kg = 4200.0
unsprung_mass_kg = 450.0
tire_stiffness_n_per_mm = 1800.0
tire_damping_ns_per_mm = 2.0
[limits]
travel_mm = 150.0
"""


def refused(tmp_path: Path, text: str, key_line: str, expected: list[str]) -> None:
    """`suspviz run` refuses the scenario `text` with exit code 2, naming the file and the
    line of `key_line` and every string of `expected`, and writes no output."""
    f = tmp_path / "bad.toml"
    f.write_text(text)
    p = subprocess.run([suspviz(), "run", str(f), "--out", str(tmp_path / "out"), "--quiet"], capture_output=True, text=True)
    assert p.returncode == 2, p.stderr
    line = text.splitlines().index(key_line) + 1
    assert f"bad.toml:{line}" in p.stderr, (line, p.stderr)
    for e in expected:
        assert e in p.stderr, (e, p.stderr)
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def report_json(folder: Path) -> dict:
    p = subprocess.run([suspviz(), "report", str(folder), "--format", "json"], check=True, capture_output=True, text=True)
    return json.loads(p.stdout)


def shortened(path: Path, duration_s: float, speeds: str | None = None) -> str:
    """A shipped scenario with a shorter road (keeps the test quick) and optionally other speeds."""
    lines = []
    for line in path.read_text().splitlines():
        if line.startswith("duration_s"):
            line = f"duration_s = {duration_s}"
        if speeds and line.startswith("speeds_kmh"):
            line = f"speeds_kmh = {speeds}"
        lines.append(line)
    return "\n".join(lines) + "\n"


@pytest.fixture(scope="session")
def c_grade(tmp_path_factory) -> Path:
    """The shipped c_grade scenario as it is (120 s, four speeds)."""
    tmp = tmp_path_factory.mktemp("c_grade")
    return run_scenario(tmp, (ROOT / "scenarios" / "c_grade.toml").read_text())


@pytest.fixture(scope="session")
def two_seeds(tmp_path_factory) -> Path:
    """random_pulse (two seeds) on a shorter road, every run traced."""
    tmp = tmp_path_factory.mktemp("two_seeds")
    return run_scenario(tmp, shortened(ROOT / "scenarios" / "random_pulse.toml", 12.0), "--timeseries", "all", "--decimate", "20")


def assert_exceedance_drawn(c: dict, path: str, curves: list) -> None:
    """The Rerun entity `path` of a recording read by `test_rrd.chunks` draws, series k, the
    cumulative exceedance of `curves[k]` (rows of spectra.parquet of one run, force and load):
    log10 of its cycles per km at 10000·log10 of each bin's lower edge in kN."""
    import numpy as np

    assert path in c, sorted(p for p in c if "spectra" in p)
    rows = [rb for static, rb in c[path] if not static]
    xs = [x for rb in rows for x in rb.column("range_log_kN_x10000").to_pylist()]
    values = [v for rb in rows for v in rb.column("Scalars:scalars").to_pylist()]
    for k, t in enumerate(curves):
        t = t[(t.range_low_kn > 0) & (t.exceedance_per_km > 0)]
        assert len(t) > 3, (path, k)
        want = {round(1e4 * np.log10(r)): np.log10(e) for r, e in zip(t.range_low_kn, t.exceedance_per_km)}
        got = {x: row[k] for x, row in zip(xs, values) if row[k] is not None and not np.isnan(row[k])}
        assert got.keys() == want.keys(), (path, k)
        for x in want:
            assert got[x] == pytest.approx(want[x], rel=1e-12, abs=1e-12), (path, k, x)


def design_block(folder: Path) -> str:
    """The `[design]` tables that the text report gives to run its design alone."""
    text = subprocess.run([suspviz(), "report", str(folder)], check=True, capture_output=True, text=True).stdout
    lines = text.splitlines()
    at = next(i for i, l in enumerate(lines) if l.startswith("to run this design alone"))
    block = []
    for l in lines[at + 1:]:
        if not l.startswith("    "):
            break
        block.append(l.strip())
    assert block and block[0].startswith("[design"), lines[at:at + 8]
    return "\n".join(block) + "\n"


def html_design_block(folder: Path) -> str:
    """The `[design]` tables in the `<pre data-design-toml>` of `suspviz report --format html`,
    unescaped."""
    import html
    import re
    page = subprocess.run([suspviz(), "report", str(folder), "--format", "html"], check=True, capture_output=True, text=True).stdout
    blocks = re.findall(r"<pre class=\"toml\" data-design-toml><code>(.*?)</code></pre>", page, re.S)
    assert len(blocks) == 1, blocks
    return html.unescape(blocks[0]) + "\n"


def without_sections(text: str, names: set[str]) -> str:
    """`text` without the TOML sections `names` (each from its header to the next)."""
    out, skip = [], False
    for line in text.splitlines():
        if line.startswith("["):
            skip = line.split("]")[0].strip("[ ") in names
        if not skip:
            out.append(line)
    return "\n".join(out) + "\n"
