"""Measured roads as the real clients read them: `suspviz road --out` (road.parquet,
road_psd.parquet, road.rrd) through pyarrow and rerun-sdk 0.36.3, its PSD against a Welch
estimate computed here with numpy, the ISO 8608 boundaries against the standard's numbers,
and a run on the shipped pavé recording its file's SHA-256 (hashlib) in the Parquet metadata
and the Rerun properties."""

import hashlib
import json
import subprocess
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
from rerun.experimental import RrdReader

from conftest import ROOT, run_scenario, suspviz
from test_rrd import chunks, rerun_cli

PAVE = ROOT / "scenarios" / "pave.toml"
PAVE_CRG = ROOT / "scenarios" / "roads" / "pave.crg"


@pytest.fixture(scope="module")
def road_out(tmp_path_factory):
    out = tmp_path_factory.mktemp("road")
    p = subprocess.run([suspviz(), "road", str(PAVE), "--format", "json", "--out", str(out)], check=True, capture_output=True, text=True)
    return out, json.loads(p.stdout)


def test_road_parquet_is_the_profile(road_out):
    out, j = road_out
    t = pq.read_table(out / "road.parquet")
    assert t.column_names == ["distance_m", "elevation_mm", "road_mm"]
    assert t.num_rows == j["samples"]
    for f in t.schema:
        assert f.metadata[b"unit"] in (b"m", b"mm")
    d = t.column("distance_m").to_numpy()
    s = j["summary"]
    assert np.allclose(np.diff(d), s["spacing_m"])
    assert d[-1] == pytest.approx(s["length_m"])
    z = t.column("elevation_mm").to_numpy()
    # Mean and trend removed; the RMS is the reported one.
    assert abs(z.mean()) < 1e-9 and abs(np.polyfit(d, z, 1)[0]) < 1e-9
    assert np.sqrt((z**2).mean()) == pytest.approx(s["rms_mm"], rel=1e-12)
    # The contact length smooths: the road under the tire is less rough than the profile.
    r = t.column("road_mm").to_numpy()
    assert s["contact_length_m"] == 0.2 and r.std() < z.std()
    meta = json.loads(t.schema.metadata[b"suspviz.road"])
    assert meta["class"] == s["class"] and meta["source"]["sha256"] == hashlib.sha256(PAVE_CRG.read_bytes()).hexdigest()


def test_road_psd_is_welchs_and_the_class_lines_are_iso_8608s(road_out):
    out, j = road_out
    t = pq.read_table(out / "road_psd.parquet").to_pandas()
    n, g = t["spatial_frequency_per_m"].to_numpy(), t["gd_m3"].to_numpy()
    # Welch, here: Hann, half overlap, segment means removed, one-sided, Σ G Δn = variance.
    z = pq.read_table(out / "road.parquet").column("elevation_mm").to_numpy() / 1e3
    dx = j["summary"]["spacing_m"]
    dn = n[0]
    seg = int(round(1 / (dn * dx)))
    w = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(seg) / seg)
    acc, count = np.zeros(seg // 2), 0
    for start in range(0, len(z) - seg + 1, seg // 2):
        x = z[start : start + seg]
        acc += np.abs(np.fft.fft((x - x.mean()) * w)[: seg // 2]) ** 2
        count += 1
    mine = acc * 2 * dx / (seg * (w**2).mean() * count)
    assert np.allclose(g, mine[1:], rtol=1e-9, atol=0)
    # The class boundaries: Gd(n0) 32, 128, ... 131072e-6 m³ at n0 = 0.1 cycle/m, w = 2.
    for k, col in enumerate(["a_b", "b_c", "c_d", "d_e", "e_f", "f_g", "g_h"]):
        assert np.allclose(t[f"boundary_{col}_m3"], 32e-6 * 4**k * (n / 0.1) ** -2, rtol=1e-12)
    gd = j["summary"]["gd_n0_m3"]
    assert np.allclose(t["fit_m3"], gd * (n / 0.1) ** -2, rtol=1e-12)
    # The class: the band of Gd(n0) between the boundaries.
    bounds = [32e-6 * 4**k for k in range(7)]
    assert "ABCDEFGH"[sum(gd >= b for b in bounds)] == j["summary"]["class"]
    # The fitted bands' averages are there and only inside the fitted band.
    lo, hi = j["summary"]["band_per_m"]
    band = t["band_gd_m3"]
    assert band.notna().sum() > 0
    assert ((t["spatial_frequency_per_m"][band.notna()] >= lo * 0.999) & (t["spatial_frequency_per_m"][band.notna()] <= hi * 1.001)).all()


def test_road_rrd_has_the_profile_the_psd_and_the_property(road_out):
    out, j = road_out
    f = out / "road.rrd"
    p = subprocess.run([rerun_cli(), "rrd", "verify", str(f)], capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr
    recs = RrdReader(str(f)).recordings()
    assert recs and recs[0].application_id == "suspviz-road"
    c = chunks(f)
    for e in ["/profile", "/psd/welch", "/psd/bands", "/psd/fit", "/psd/classes"]:
        assert e in c, f"{e} missing: {sorted(c)}"
    rows = sum(b.num_rows for s, b in c["/profile"] if not s)
    assert rows == j["samples"]
    prop = c["/__properties/road"][0][1]
    assert prop.column("sha256").to_pylist()[0][0] == hashlib.sha256(PAVE_CRG.read_bytes()).hexdigest()
    assert prop.column("class").to_pylist()[0][0] == j["summary"]["class"]
    assert prop.column("iri_m_per_km").to_pylist()[0][0] == pytest.approx(j["summary"]["iri_m_per_km"], rel=1e-12)


def test_a_run_on_the_pave_records_its_road(tmp_path):
    text = PAVE.read_text().replace('file = "roads/pave.crg"', f'file = "{PAVE_CRG.as_posix()}"')
    text = text.replace("speeds_kmh = [20.0, 40.0, 60.0]", "speeds_kmh = [40.0]")
    folder = run_scenario(tmp_path, text, "--timeseries", "none")
    sha = hashlib.sha256(PAVE_CRG.read_bytes()).hexdigest()
    for t in ["indexes", "frequency"]:
        meta = pq.read_metadata(folder / f"{t}.parquet").metadata
        assert meta[b"suspviz.road.sha256"].decode() == sha
        assert meta[b"suspviz.road.file"].decode() == PAVE_CRG.as_posix()
        assert float(meta[b"suspviz.road.lateral_m"]) == 0.3
    prop = chunks(folder / "sweeps.rrd")["/__properties/road"][0][1]
    assert prop.column("sha256").to_pylist()[0][0] == sha
    assert prop.column("lateral_m").to_pylist()[0][0] == 0.3
    rep = json.loads(subprocess.run([suspviz(), "report", str(folder), "--format", "json"], check=True, capture_output=True, text=True).stdout)
    assert rep["road"]["sha256"] == sha and rep["road"]["class"] in list("ABCDEFGH")


def test_a_parquet_profile_written_by_pyarrow_reads_as_written(tmp_path):
    import pyarrow as pa

    rng = np.random.default_rng(5)
    dx = 0.05
    d = np.arange(4001) * dx
    z_m = np.cumsum(rng.normal(0, 1e-3, d.size)) + 0.02 * d  # a random walk on a 2 % grade
    # Another column order, other names, float32 elevation in m: named in the scenario.
    pq.write_table(pa.table({"z_m": pa.array(z_m.astype(np.float32)), "station": pa.array(d)}), tmp_path / "walk.parquet")
    scen = (ROOT / "scenarios" / "pave.toml").read_text()
    scen = scen.replace('file = "roads/pave.crg"', 'file = "walk.parquet"\ndistance_column = "station"\nelevation_column = "z_m"')
    scen = scen.replace("lateral_m = 0.3", "").replace("contact_length_m = 0.2", "")
    (tmp_path / "walk.toml").write_text(scen)
    j = json.loads(subprocess.run([suspviz(), "road", str(tmp_path / "walk.toml"), "--format", "json"], check=True, capture_output=True, text=True).stdout)
    z = z_m.astype(np.float32).astype(np.float64)
    b, a = np.polyfit(d, z, 1)
    r = z - (a + b * d)
    s = j["summary"]
    assert s["source"]["format"] == "parquet" and s["length_m"] == pytest.approx(200.0)
    assert s["rms_mm"] == pytest.approx(np.sqrt((r**2).mean()) * 1e3, rel=1e-9)
    assert s["grade_percent"] == pytest.approx(b * 100, rel=1e-9)
    # Without the column names it says which columns there are.
    p = subprocess.run([suspviz(), "road", str(tmp_path / "walk.parquet")], capture_output=True, text=True)
    assert p.returncode == 2 and "distance_m" in p.stderr and "station" in p.stderr and "walk.parquet" in p.stderr


def _profile(n=2001, dx=0.05, seed=9):
    rng = np.random.default_rng(seed)
    d = np.arange(n) * dx
    return d, np.cumsum(rng.normal(0, 0.5, n))  # mm


def _summary(path):
    p = subprocess.run([suspviz(), "road", str(path), "--format", "json"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout)["summary"]


@pytest.mark.parametrize("codec", ["gzip", "brotli", "lz4", "zstd", "none"])
def test_a_parquet_profile_reads_in_every_codec_pandas_writes(tmp_path, codec):
    """A profile written by pandas with any of Parquet's codecs describes as the snappy one."""
    import pandas as pd

    d, z = _profile()
    df = pd.DataFrame({"distance_m": d, "elevation_mm": z})
    df.to_parquet(tmp_path / "snappy.parquet", compression="snappy")
    df.to_parquet(tmp_path / f"{codec}.parquet", compression=None if codec == "none" else codec)
    want, got = _summary(tmp_path / "snappy.parquet"), _summary(tmp_path / f"{codec}.parquet")
    for k in ("length_m", "rms_mm", "grade_percent", "iri_m_per_km"):
        assert got[k] == want[k], (codec, k)


def test_quoted_csv_fields_read_as_pandas_and_spreadsheets_write_them(tmp_path):
    """RFC 4180 quotes: a text column with commas (as pandas quotes it) and a file quoted
    throughout read as the plain file; a header that names the profile's column twice, and
    a file separated by semicolons, are refused by name (exit 2)."""
    import csv

    import pandas as pd

    d, z = _profile()
    plain = tmp_path / "plain.csv"
    pd.DataFrame({"distance_m": d, "elevation_mm": z}).to_csv(plain, index=False)
    noted = tmp_path / "noted.csv"
    pd.DataFrame({"distance_m": d, "elevation_mm": z, "note": ["left lane, wet"] * d.size}).to_csv(noted, index=False)
    assert '"left lane, wet"' in noted.read_text()
    quoted = tmp_path / "quoted.csv"
    pd.DataFrame({"distance_m": d, "elevation_mm": z}).to_csv(quoted, index=False, quoting=csv.QUOTE_ALL)
    want = _summary(plain)
    for f in (noted, quoted):
        got = _summary(f)
        for k in ("length_m", "rms_mm", "grade_percent", "iri_m_per_km"):
            assert got[k] == want[k], (f.name, k)
    twice = tmp_path / "twice.csv"
    twice.write_text("distance_m,elevation_mm,elevation_mm\n0,0,1\n1,0.5,2\n2,0.7,3\n")
    semi = tmp_path / "semi.csv"
    semi.write_text("distance_m;elevation_mm\n0;0,0\n1;0,5\n")
    for f, want in [(twice, ['"elevation_mm" 2 times']), (semi, ["separated by semicolons"])]:
        p = subprocess.run([suspviz(), "road", str(f)], capture_output=True, text=True)
        assert p.returncode == 2 and f.name in p.stderr, p.stderr
        for w in want:
            assert w in p.stderr, (w, p.stderr)


def test_a_crg_header_with_a_zero_lateral_increment_or_a_key_twice_is_refused_at_its_line(tmp_path):
    """LONG_SECTION_V_INCREMENT = 0 (it gave a count of -9223372036854775808 sections) and a
    $ROAD_CRG key given twice are refused at their line, naming the key (exit 2)."""
    raw = (ROOT / "scenarios" / "roads" / "pave.crg").read_bytes()
    # The header's text lines, up to the binary data after the `$$$$...` line.
    end = raw.index(b"\n$$$$") + 1
    lines = raw[:end].split(b"\n")
    rest = raw[end:]
    at = next(i for i, l in enumerate(lines) if l.startswith(b"LONG_SECTION_V_INCREMENT"))
    inc = next(i for i, l in enumerate(lines) if l.startswith(b"REFERENCE_LINE_INCREMENT"))
    zero = lines.copy()
    zero[at] = b"LONG_SECTION_V_INCREMENT = 0.0"
    twice = lines[: inc + 1] + [lines[inc]] + lines[inc + 1:]
    for name, head, line, want in [
        ("zero.crg", zero, at + 1, "LONG_SECTION_V_INCREMENT = 0 must be > 0"),
        ("twice.crg", twice, inc + 2, f"REFERENCE_LINE_INCREMENT is given again (first on line {inc + 1})"),
    ]:
        f = tmp_path / name
        f.write_bytes(b"\n".join(head) + rest)
        p = subprocess.run([suspviz(), "road", str(f)], capture_output=True, text=True)
        assert p.returncode == 2, (name, p.stderr)
        assert f"line {line}: " in p.stderr and want in p.stderr, (name, p.stderr)
    # The file as shipped still reads.
    assert _summary(ROOT / "scenarios" / "roads" / "pave.crg")["length_m"] > 0


def test_a_flat_profile_is_said_flat_and_a_lateral_of_minus_zero_is_zero(tmp_path):
    """A constant profile has no ISO 8608 class because it is flat (its PSD is zero), not
    because it is short or coarse; `--lateral-m -0` is the reference line, said as 0."""
    f = tmp_path / "flat.csv"
    f.write_text("distance_m,elevation_mm\n" + "".join(f"{0.05 * i:.2f},5.0\n" for i in range(1001)))
    p = subprocess.run([suspviz(), "road", str(f)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "flat once its mean and grade are removed" in p.stdout and "too short or too coarse" not in p.stdout, p.stdout
    assert "grade 0.000 %" in p.stdout, p.stdout
    p = subprocess.run([suspviz(), "road", str(PAVE_CRG), "--lateral-m", "-0"], capture_output=True, text=True)
    assert p.returncode == 0 and "lateral 0 m" in p.stdout and "-0 m" not in p.stdout, (p.stdout, p.stderr)
