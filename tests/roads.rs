//! Measured roads (docs/model.md §3.6–3.7), against answers computed here, independently of
//! suspviz's own road code:
//!
//! - the ISO 8608 class of the generated C-grade road of `scenarios/c_grade.toml`;
//! - the class and `Gd(n0)` (within 10 %) of profiles summed here from sinusoids of a known
//!   ISO 8608 PSD;
//! - the IRI of sine profiles against the golden car's steady-state response, computed here
//!   from its transfer function with the 250 mm moving average's exact sinc gain (1 %); the
//!   IRI of a flat profile and of a pure grade (0);
//! - a sine profile driven as a file gives the indexes of the built-in sine road; with a
//!   contact length, those of a sine road of the amplitude times the moving average's gain;
//! - the four OpenCRG data formats read to the same long section (KRBI and KDBI written here
//!   from the spec: big-endian IEEE, 80-byte records, the last padded with NaN), NaN keeps
//!   the last value across, lateral offsets interpolate between long sections;
//! - bad files: exit code 2, the file and the line or record named, no output written;
//! - a run on a profile records the file's name, SHA-256 and lateral offset, the report names
//!   the class and IRI, and `replay --verify` refuses a changed copy of the file;
//! - the engine runs each speed for its own duration (the profile's length at that speed), on
//!   its road's tape as alone;
//! - a 10 km profile at 1 cm (1 M points) is read and classified in under a second.

use std::path::{Path, PathBuf};

mod common;

use common::suspviz;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn samples() -> PathBuf {
    repo().join("tests/roads")
}

/// `suspviz road ARGS --format json`, parsed.
fn road_json(args: &[&str]) -> serde_json::Value {
    let out = suspviz()
        .arg("road")
        .args(args)
        .args(["--format", "json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "suspviz road {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn f(v: &serde_json::Value, key: &str) -> f64 {
    v["summary"][key]
        .as_f64()
        .unwrap_or_else(|| panic!("no number {key} in {v}"))
}

fn write_csv(path: &Path, dx: f64, z_m: &[f64]) {
    let mut s = String::from("distance_m,elevation_mm\n");
    for (i, z) in z_m.iter().enumerate() {
        s.push_str(&format!("{},{}\n", i as f64 * dx, z * 1e3));
    }
    std::fs::write(path, s).unwrap();
}

// ---------------------------------------------------------------------------------------
// ISO 8608 class

#[test]
fn the_generated_c_grade_road_classifies_as_c() {
    for speed in ["10", "40"] {
        let j = road_json(&[
            repo().join("scenarios/c_grade.toml").to_str().unwrap(),
            "--speed-kmh",
            speed,
        ]);
        assert_eq!(
            j["summary"]["class"], "C",
            "at {speed} km/h: {}",
            j["summary"]
        );
        // The scenario's own number: Gq(n0) = 256e-6 m³ (ISO 8608 class C's geometric mean).
        let g = f(&j, "gd_n0_m3");
        assert!(
            (g / 256e-6 - 1.0).abs() < 0.25,
            "at {speed} km/h Gd(n0) = {g}"
        );
    }
}

/// A profile of sinusoids at `n = k·dn` with amplitudes `sqrt(2·Gd(n)·dn)`, `Gd(n) =
/// gd_n0·(n/0.1)⁻²`, over ISO 8608's band, random phases.
fn iso_profile(gd_n0: f64, length: f64, dx: f64, seed: u64) -> Vec<f64> {
    let dn = 1.0 / length;
    let mut rng = common::Rng(seed);
    let sines: Vec<(f64, f64, f64)> = (((0.011 / dn).ceil() as usize)..=((2.83 / dn) as usize))
        .map(|k| {
            let n = k as f64 * dn;
            let a = (2.0 * gd_n0 * (n / 0.1f64).powi(-2) * dn).sqrt();
            (
                std::f64::consts::TAU * n,
                a,
                std::f64::consts::TAU * rng.uniform(),
            )
        })
        .collect();
    let rows = (length / dx).round() as usize + 1;
    (0..rows)
        .map(|i| {
            sines
                .iter()
                .map(|(w, a, p)| a * (w * i as f64 * dx + p).sin())
                .sum()
        })
        .collect()
}

#[test]
fn sums_of_sinusoids_of_a_known_psd_classify_as_their_grade() {
    let dir = tempfile::tempdir().unwrap();
    // Class geometric means (ISO 8608 Table 1), well inside their classes.
    for (class, gd, seed) in [("B", 64e-6, 7), ("D", 1024e-6, 11), ("F", 16384e-6, 13)] {
        let p = dir.path().join(format!("iso_{class}.csv"));
        write_csv(&p, 0.1, &iso_profile(gd, 2000.0, 0.1, seed));
        let j = road_json(&[p.to_str().unwrap()]);
        assert_eq!(j["summary"]["class"], class, "{}", j["summary"]);
        let g = f(&j, "gd_n0_m3");
        assert!(
            (g / gd - 1.0).abs() < 0.10,
            "class {class}: Gd(n0) = {g}, written {gd}"
        );
        let w = f(&j, "free_waviness");
        assert!((w - 2.0).abs() < 0.15, "class {class}: free waviness {w}");
    }
}

// ---------------------------------------------------------------------------------------
// IRI

/// The golden car's `(zs − zu)/y` at angular frequency `w`, from its equations
/// `zs'' = −k2(zs−zu) − c(zs'−zu')`, `µ zu'' = k2(zs−zu) + c(zs'−zu') − k1(zu−y)`.
fn golden_relative(w: f64) -> f64 {
    let (k1, k2, c, mu) = (653.0f64, 63.3f64, 6.0f64, 0.15f64);
    // Complex arithmetic by hand: (a, b) = a + jb.
    let mul = |x: (f64, f64), y: (f64, f64)| (x.0 * y.0 - x.1 * y.1, x.0 * y.1 + x.1 * y.0);
    let s = (k2, w * c); // k2 + jωc
    let a11 = (s.0 - w * w, s.1);
    let a22 = (s.0 + k1 - mu * w * w, s.1);
    let ss = mul(s, s);
    let p = mul(a11, a22);
    let det = (p.0 - ss.0, p.1 - ss.1);
    // zs = s·k1/det, zu = a11·k1/det: zs − zu = (s − a11)·k1/det = ω²·k1/det.
    let num = w * w * k1;
    num / (det.0 * det.0 + det.1 * det.1).sqrt()
}

#[test]
fn the_iri_of_a_sine_is_the_golden_cars_steady_state_response() {
    let dir = tempfile::tempdir().unwrap();
    let v = 80.0 / 3.6;
    let base = 0.25f64;
    for (wavelength, amplitude) in [(1.0, 0.002), (2.5, 0.005), (8.0, 0.01), (20.0, 0.02)] {
        let dx = 0.01;
        let periods = (3000.0 / wavelength) as usize;
        let length = periods as f64 * wavelength;
        let rows = (length / dx).round() as usize + 1;
        let k = std::f64::consts::TAU / wavelength;
        let z: Vec<f64> = (0..rows)
            .map(|i| amplitude * (k * i as f64 * dx).sin())
            .collect();
        let p = dir.path().join(format!("sine_{wavelength}.csv"));
        write_csv(&p, dx, &z);
        let j = road_json(&[p.to_str().unwrap()]);
        let iri = f(&j, "iri_m_per_km");
        // The moving average over B of a sine: gain sin(πB/λ)/(πB/λ), no phase.
        let u = std::f64::consts::PI * base / wavelength;
        let gain = u.sin() / u;
        let w = k * v;
        // Mean |relative velocity| = (2/π)·ω·|(zs−zu)/y|·A·gain, per unit length: / V.
        let expect =
            2.0 / std::f64::consts::PI * w * golden_relative(w) * amplitude * gain / v * 1e3;
        assert!(
            (iri / expect - 1.0).abs() < 0.01,
            "λ = {wavelength} m: IRI {iri} m/km, the golden car's steady state {expect} m/km"
        );
    }
}

#[test]
fn a_flat_road_or_a_pure_grade_has_an_iri_of_zero() {
    let dir = tempfile::tempdir().unwrap();
    let flat = dir.path().join("flat.csv");
    write_csv(&flat, 0.05, &vec![0.0; 2001]);
    let j = road_json(&[flat.to_str().unwrap()]);
    assert_eq!(f(&j, "iri_m_per_km"), 0.0);
    assert_eq!(f(&j, "rms_mm"), 0.0);
    let grade = dir.path().join("grade.csv");
    write_csv(
        &grade,
        0.05,
        &(0..2001)
            .map(|i| 0.3 + 0.04 * i as f64 * 0.05)
            .collect::<Vec<_>>(),
    );
    let j = road_json(&[grade.to_str().unwrap()]);
    assert!(f(&j, "iri_m_per_km").abs() < 1e-9, "{}", j["summary"]);
    assert!(
        (f(&j, "grade_percent") - 4.0).abs() < 1e-9,
        "the grade is reported: {}",
        j["summary"]
    );
}

// ---------------------------------------------------------------------------------------
// Driving a profile

const SINE_RUN: &str = "[limits]
travel_mm = 150.0

[run]
speeds_kmh = [20.0, 40.0, 60.0]
dt_s = 0.001
warmup_s = 2.0

[design]
stiffness_n_per_mm = 500.0
tension_damping_ns_per_mm = 45.0
compression_damping_ns_per_mm = 25.0
";

fn scenario(dir: &Path, name: &str, road: &str) -> suspviz::Scenario {
    let text = format!(
        "name = \"{name}\"\n{}{SINE_RUN}\n[road]\n{road}",
        common::VEHICLE
    );
    let path = common::write(dir, &format!("{name}.toml"), &text);
    suspviz::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn stats(s: &suspviz::Scenario) -> Vec<suspviz::physics::RunStats> {
    use suspviz::physics::{Load, RunSpec};
    let suspviz::Plan::Design(d) = s.plan else {
        panic!("a design scenario")
    };
    let runs: Vec<RunSpec> = Load::BOTH
        .iter()
        .map(|&load| RunSpec {
            suspension: d,
            load,
        })
        .collect();
    (0..s.speeds_kmh.len())
        .flat_map(|i| {
            suspviz::physics::Sim::new(&s.vehicle, &runs, &s.sim_at(i))
                .road(&s.road, s.speeds_kmh[i] / 3.6, 1)
                .stats()
        })
        .collect()
}

fn close(a: &[suspviz::physics::RunStats], b: &[suspviz::physics::RunStats], tol: f64, what: &str) {
    for (x, y) in a.iter().zip(b) {
        for (p, q, name) in [
            (
                x.rms_sprung_acceleration_m_s2,
                y.rms_sprung_acceleration_m_s2,
                "RMS sprung acceleration",
            ),
            (x.rms_workspace_m, y.rms_workspace_m, "RMS workspace"),
            (
                x.rms_tire_load_coefficient,
                y.rms_tire_load_coefficient,
                "RMS tire load",
            ),
        ] {
            assert!((p / q - 1.0).abs() < tol, "{what}: {name} {p} against {q}");
        }
    }
}

/// `A·sin(2πx/λ)` over whole periods and a half (so its least-squares trend is exactly 0), more
/// than 12 s at 60 km/h.
fn sine_file(dir: &Path, amplitude: f64, wavelength: f64, dx: f64) -> PathBuf {
    let length = ((220.0 / wavelength).ceil() + 0.5) * wavelength;
    let rows = (length / dx).round() as usize + 1;
    let k = std::f64::consts::TAU / wavelength;
    let p = dir.join("sine.csv");
    write_csv(
        &p,
        dx,
        &(0..rows)
            .map(|i| amplitude * (k * i as f64 * dx).sin())
            .collect::<Vec<_>>(),
    );
    p
}

#[test]
fn a_sine_profile_drives_like_the_sine_road() {
    let dir = tempfile::tempdir().unwrap();
    let (a, l) = (0.01, 4.0);
    sine_file(dir.path(), a, l, 0.005);
    let file = scenario(
        dir.path(),
        "file",
        "kind = \"profile\"\nfile = \"sine.csv\"\nduration_s = 12.0\n",
    );
    let sine = scenario(
        dir.path(),
        "sine",
        &format!(
            "kind = \"sine\"\namplitude_mm = {}\nwavelength_m = {l}\nduration_s = 12.0\n",
            a * 1e3
        ),
    );
    close(&stats(&file), &stats(&sine), 0.01, "point follower");
}

#[test]
fn a_contact_length_is_the_moving_average_of_the_profile() {
    let dir = tempfile::tempdir().unwrap();
    let (a, l, c) = (0.01, 1.2, 0.3);
    let u = std::f64::consts::PI * c / l;
    let gain = u.sin() / u;
    let sine = scenario(
        dir.path(),
        "sine",
        &format!(
            "kind = \"sine\"\namplitude_mm = {}\nwavelength_m = {l}\nduration_s = 12.0\n",
            a * gain * 1e3
        ),
    );
    // 0.3 m is 60 spacings of 5 mm (the moving average's cells are precomputed) and 42.9 of 7 mm
    // (the general form).
    for dx in [0.005, 0.007] {
        sine_file(dir.path(), a, l, dx);
        let file = scenario(
            dir.path(),
            "file",
            &format!(
                "kind = \"profile\"\nfile = \"sine.csv\"\ncontact_length_m = {c}\nduration_s = 12.0\n"
            ),
        );
        close(
            &stats(&file),
            &stats(&sine),
            0.01,
            &format!("contact length, spacing {dx} m"),
        );
    }
    sine_file(dir.path(), a, l, 0.005);
    // And it matters: the point follower over the same file is another road.
    let point = scenario(
        dir.path(),
        "point",
        "kind = \"profile\"\nfile = \"sine.csv\"\nduration_s = 12.0\n",
    );
    let (p, s) = (stats(&point), stats(&sine));
    assert!(
        (p[0].rms_sprung_acceleration_m_s2 / s[0].rms_sprung_acceleration_m_s2 - 1.0).abs() > 0.1
    );
}

#[test]
fn the_duration_defaults_to_the_profiles_length_at_each_speed() {
    let dir = tempfile::tempdir().unwrap();
    write_csv(
        &dir.path().join("r.csv"),
        0.1,
        &iso_profile(256e-6, 300.0, 0.1, 3),
    );
    let s = scenario(dir.path(), "r", "kind = \"profile\"\nfile = \"r.csv\"\n");
    for (v, d) in s.speeds_kmh.iter().zip(&s.durations_s) {
        assert!((d * v / 3.6 - 300.0).abs() < 1e-9, "{v} km/h: {d} s");
    }
    assert_eq!(
        s.road_laps()
            .iter()
            .map(|l| (l * 1e9).round() / 1e9)
            .collect::<Vec<_>>(),
        vec![1.0; 3]
    );
    let longer = scenario(
        dir.path(),
        "r2",
        "kind = \"profile\"\nfile = \"r.csv\"\nduration_s = 36.0\n",
    );
    // 36 s at 60 km/h is 600 m: twice over the 300 m profile.
    assert!((longer.road_laps()[2] - 2.0).abs() < 1e-9);
}

// ---------------------------------------------------------------------------------------
// OpenCRG

/// The data rows of an LRFI sample (7 channels, `*missing*` as NaN), read here by its fixed
/// 10-character fields.
fn lrfi_rows(text: &str) -> Vec<Vec<f64>> {
    let data = &text[text.find("\n$$$$").unwrap() + 1..];
    data.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            (0..l.len().div_ceil(10))
                .map(|k| {
                    let t = l[k * 10..((k + 1) * 10).min(l.len())].trim();
                    if t.starts_with('*') {
                        f64::NAN
                    } else {
                        t.parse().unwrap()
                    }
                })
                .collect()
        })
        .collect()
}

/// A binary CRG file with `rows` as data: KRBI (float32) or KDBI (float64), big-endian,
/// records of 80 bytes filled in sequence, the last padded with NaN.
fn write_binary(
    path: &Path,
    double: bool,
    rows: &[Vec<f64>],
    increment: f64,
    v_right: f64,
    v_inc: f64,
) {
    let ch = rows[0].len();
    let mut head = String::from("$CT\nwritten by tests/roads.rs\n$ROAD_CRG\n");
    head += &format!(
        "REFERENCE_LINE_INCREMENT = {increment}\nLONG_SECTION_V_RIGHT = {v_right}\nLONG_SECTION_V_INCREMENT = {v_inc}\n$\n"
    );
    head += &format!(
        "$KD_Definition\n#:{}\n",
        if double { "KDBI" } else { "KRBI" }
    );
    for k in 0..ch {
        head += &format!("D:long section {},m\n", k + 1);
    }
    head += "$\n";
    head += &"$".repeat(80);
    head += "\n";
    let mut bytes = head.into_bytes();
    let size = if double { 8 } else { 4 };
    let mut n = 0;
    let push = |v: f64, b: &mut Vec<u8>| {
        if double {
            b.extend_from_slice(&v.to_be_bytes())
        } else {
            b.extend_from_slice(&(v as f32).to_be_bytes())
        }
    };
    for r in rows {
        for &v in r {
            push(v, &mut bytes);
            n += 1;
        }
    }
    while (n * size) % 80 != 0 {
        push(f64::NAN, &mut bytes);
        n += 1;
    }
    std::fs::write(path, bytes).unwrap();
}

#[test]
fn the_four_crg_formats_read_the_same_long_section() {
    let dir = tempfile::tempdir().unwrap();
    let lrfi = samples().join("handmade_straight.crg");
    let rows = lrfi_rows(&std::fs::read_to_string(&lrfi).unwrap());
    assert_eq!(rows.len(), 23);
    let (krbi, kdbi) = (dir.path().join("k.crg"), dir.path().join("d.crg"));
    write_binary(&krbi, false, &rows, 1.0, -1.5, 0.5);
    write_binary(&kdbi, true, &rows, 1.0, -1.5, 0.5);
    // 23 rows × 7 channels = 161 numbers: KRBI 20 a record (the last padded), KDBI 10.
    assert_ne!((23 * 7) % 20, 0);
    for lateral in ["0", "-1.5", "0.25", "1.5"] {
        let js: Vec<serde_json::Value> = [
            &lrfi,
            &samples().join("handmade_straight_double.crg"),
            &krbi,
            &kdbi,
        ]
        .iter()
        .map(|p| road_json(&[p.to_str().unwrap(), "--lateral-m", lateral]))
        .collect();
        for j in &js[1..] {
            assert_eq!(j["summary"]["length_m"], js[0]["summary"]["length_m"]);
            let (a, b) = (f(j, "rms_mm"), f(&js[0], "rms_mm"));
            assert!(
                (a - b).abs() < 1e-4,
                "lateral {lateral}: rms {a} against LRFI's {b}"
            );
            assert!((f(j, "mean_mm") - f(&js[0], "mean_mm")).abs() < 1e-4);
        }
        assert_eq!(js[2]["summary"]["source"]["format"], "KRBI");
        assert_eq!(js[3]["summary"]["source"]["format"], "KDBI");
    }
}

/// Mean of the long section the road command writes into road.parquet, mm.
fn profile_mm(args: &[&str]) -> Vec<f64> {
    use arrow::array::AsArray;
    let out = tempfile::tempdir().unwrap();
    let o = suspviz()
        .arg("road")
        .args(args)
        .arg("--out")
        .arg(out.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let file = std::fs::File::open(out.path().join("road.parquet")).unwrap();
    let r = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(file)
        .unwrap()
        .build()
        .unwrap();
    let mut z = Vec::new();
    for b in r {
        let b = b.unwrap();
        z.extend(
            b.column_by_name("elevation_mm")
                .unwrap()
                .as_primitive::<arrow::datatypes::Float64Type>()
                .values()
                .iter()
                .copied(),
        );
    }
    z
}

fn detrended(z: &[f64]) -> Vec<f64> {
    let n = z.len() as f64;
    let xm = (n - 1.0) / 2.0;
    let zm = z.iter().sum::<f64>() / n;
    let sxz: f64 = z
        .iter()
        .enumerate()
        .map(|(i, v)| (i as f64 - xm) * (v - zm))
        .sum();
    let sxx: f64 = (0..z.len()).map(|i| (i as f64 - xm).powi(2)).sum();
    z.iter()
        .enumerate()
        .map(|(i, v)| v - zm - sxz / sxx * (i as f64 - xm))
        .collect()
}

#[test]
fn crg_nan_keeps_the_last_value_across_and_laterals_interpolate() {
    let lrfi = samples().join("handmade_straight.crg");
    let rows = lrfi_rows(&std::fs::read_to_string(&lrfi).unwrap());
    let s = |lateral: &str| profile_mm(&[lrfi.to_str().unwrap(), "--lateral-m", lateral]);
    // Section 1 (v = −1.5 m) is *missing* in rows 8 and 9: section 2's values there.
    let expect: Vec<f64> = rows
        .iter()
        .map(|r| if r[0].is_nan() { r[1] } else { r[0] } * 1e3)
        .collect();
    for (a, b) in s("-1.5").iter().zip(detrended(&expect)) {
        assert!((a - b).abs() < 1e-9, "{a} against {b}");
    }
    // v = 0.25 m: halfway between sections 4 (v = 0) and 5 (v = 0.5).
    let expect: Vec<f64> = rows.iter().map(|r| 0.5 * (r[3] + r[4]) * 1e3).collect();
    for (a, b) in s("0.25").iter().zip(detrended(&expect)) {
        assert!((a - b).abs() < 1e-9, "{a} against {b}");
    }
}

// ---------------------------------------------------------------------------------------
// Bad files

/// `suspviz road FILE --out DIR` must fail with exit code 2, its message naming the file and
/// containing `words`, and write nothing.
fn refused(file: &Path, extra: &[&str], words: &[&str]) {
    let out = tempfile::tempdir().unwrap();
    let dest = out.path().join("o");
    let o = suspviz()
        .arg("road")
        .arg(file)
        .args(extra)
        .arg("--out")
        .arg(&dest)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{}: {err}", file.display());
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        err.contains(&*file.file_name().unwrap().to_string_lossy()),
        "the message names the file: {err}"
    );
    for w in words {
        assert!(err.contains(w), "{:?} is not in: {err}", w);
    }
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    assert!(!dest.exists(), "nothing is written");
}

#[test]
fn bad_profile_files_are_refused_with_their_line_or_record() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let w = |name: &str, text: &str| common::write(d, name, text);
    refused(&d.join("missing.csv"), &[], &["cannot read the road file"]);
    refused(
        &w("col.csv", "distance_m,height\n0,1\n1,2\n"),
        &[],
        &["elevation_mm", "height"],
    );
    refused(
        &w(
            "nomono.csv",
            "distance_m,elevation_mm\n0,1\n0.1,2\n0.2,1\n0.15,3\n0.3,1\n",
        ),
        &[],
        &["line 5", "0.15", "increase"],
    );
    refused(
        &w(
            "gap.csv",
            "distance_m,elevation_mm\n0,1\n0.1,2\n0.2,1\n0.9,3\n1.0,1\n1.1,1\n1.2,1\n1.3,1\n1.4,1\n",
        ),
        &[],
        &["line 5", "evenly spaced"],
    );
    // Steps below a nanometre are quoted as they are, not rounded to 0.
    refused(
        &w(
            "tiny.csv",
            "distance_m,elevation_mm\n0,1\n1e-29,2\n3e-29,2\n",
        ),
        &[],
        &["line 3", "a step of 1e-29 m where the spacing is 2e-29 m"],
    );
    refused(
        &w("nan.csv", "distance_m,elevation_mm\n0,1\n0.1,nan\n0.2,1\n"),
        &[],
        &["line 3", "finite"],
    );
    refused(
        &w("text.csv", "distance_m,elevation_mm\n0,1\n0.1,abc\n"),
        &[],
        &["line 3", "abc"],
    );
    refused(
        &w("empty.csv", "distance_m,elevation_m\n"),
        &[],
        &["no data"],
    );
    // Finite, but beyond any road: the profile's statistics would overflow into NaN.
    refused(
        &w(
            "huge.csv",
            "distance_m,elevation_m\n0,0.01\n0.05,0.01\n0.1,1e307\n0.15,0.01\n",
        ),
        &[],
        &["line 4", "elevation 1e307 m", "out of range"],
    );
    refused(
        &w(
            "far.csv",
            "distance_m,elevation_mm\n1e300,1\n1.00000000001e300,2\n",
        ),
        &[],
        &["line 2", "distance 1e300 m", "out of range"],
    );
    // An elevation in mm is quoted in mm, as the file gives it.
    refused(
        &w(
            "deep.csv",
            "distance_m,elevation_mm\n0,1\n0.05,-1e300\n0.1,2\n",
        ),
        &[],
        &["line 3", "elevation -1e300 mm", "within ±10000000 mm"],
    );
    refused(&w("ext.txt", "x"), &[], &["unknown road file type"]);
    refused(
        &w("lat.csv", "distance_m,elevation_mm\n0,1\n0.1,2\n"),
        &["--lateral-m", "0.5"],
        &["lateral_m"],
    );

    let head = "$CT\nx\n$ROAD_CRG\nREFERENCE_LINE_INCREMENT = 1.0\nLONG_SECTION_V_INCREMENT = 0.5\n$\n$KD_Definition\n#:LRFI\nD:long section 1,m\nD:long section 2,m\n$\n$$$$\n";
    refused(&w("nodata.crg", head), &[], &["no data"]);
    refused(
        &w("noseparator.crg", &head.replace("$$$$\n", "")),
        &[],
        &["no data", "$$$$"],
    );
    refused(
        &w(
            "reclen.crg",
            &format!("{head} 0.0000000 0.0000000 0.0000000\n"),
        ),
        &[],
        &["line 13", "wrong record length"],
    );
    refused(
        &w("nannum.crg", &format!("{head} 0.0000000 0.00x0000\n")),
        &[],
        &["line 13", "not a number"],
    );
    refused(
        &w(
            "nanonly.crg",
            &format!("{head}*missing*  1.0\n*missing*  2.0\n*missing*  1.0\n"),
        ),
        &["--lateral-m", "-0.25"],
        &["long section 1", "only NaN"],
    );
    refused(
        &w(
            "nanrow.crg",
            &format!("{head} 0.0       1.0\n*missing* *missing*\n 0.0       1.0\n"),
        ),
        &["--lateral-m", "0.25"],
        &["data row 2", "only NaN"],
    );
    refused(
        &w(
            "hugecrg.crg",
            &format!("{head} 0.0       1.0\n 1.0e308   1.0\n 0.0       1.0\n"),
        ),
        &["--lateral-m", "-0.25"],
        &["data row 2", "elevation 1e308 m", "out of range"],
    );
    refused(
        &w(
            "outside.crg",
            &format!("{head} 0.0       1.0\n 0.0       1.0\n"),
        ),
        &["--lateral-m", "3"],
        &["lateral_m = 3", "outside"],
    );
    let bin = d.join("bin.crg");
    write_binary(
        &bin,
        false,
        &[vec![0.0, 1.0], vec![0.0, 1.0], vec![0.0, 1.0]],
        1.0,
        -0.25,
        0.5,
    );
    let mut bytes = std::fs::read(&bin).unwrap();
    bytes.truncate(bytes.len() - 3);
    std::fs::write(&bin, &bytes).unwrap();
    refused(&bin, &[], &["wrong record length", "80-byte records"]);
    let unpadded = d.join("unpadded.crg");
    // 3 rows × 3 channels = 9 numbers, 11 of padding; the last one not NaN: 20 = 6·3 + 2.
    write_binary(
        &unpadded,
        false,
        &[
            vec![0.0, 1.0, 2.0],
            vec![0.0, 1.0, 2.0],
            vec![0.0, 1.0, 2.0],
        ],
        1.0,
        -0.5,
        0.5,
    );
    let mut bytes = std::fs::read(&unpadded).unwrap();
    let n = bytes.len();
    bytes[n - 4..].copy_from_slice(&1.0f32.to_be_bytes());
    std::fs::write(&unpadded, &bytes).unwrap();
    refused(&unpadded, &[], &["record 1", "padded with NaN"]);
}

#[test]
fn a_scenario_on_a_bad_profile_is_refused_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    common::write(
        dir.path(),
        "bad.csv",
        "distance_m,elevation_mm\n0,1\n0.1,2\n0.2,1\n0.15,3\n",
    );
    let text = format!(
        "name = \"bad\"\n{}{SINE_RUN}\n[road]\nkind = \"profile\"\nfile = \"bad.csv\"\n",
        common::VEHICLE
    );
    let scen = common::write(dir.path(), "bad.toml", &text);
    let out = dir.path().join("rec");
    let o = suspviz()
        .arg("run")
        .arg(&scen)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    for w in ["bad.toml:", "road.file", "bad.csv", "line 5", "increase"] {
        assert!(err.contains(w), "{w:?} is not in {err}");
    }
    assert!(!out.join("bad").exists());
    // A key of another kind is refused as for every road.
    let text = text.replace("file = \"bad.csv\"", "file = \"bad.csv\"\ngrade = \"C\"");
    let scen = common::write(dir.path(), "bad2.toml", &text);
    let o = suspviz().arg("check").arg(&scen).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        err.contains("road.grade") && err.contains("does not apply to kind = \"profile\""),
        "{err}"
    );
}

// ---------------------------------------------------------------------------------------
// A run on a profile

fn sha256_hex(p: &Path) -> String {
    // An independent SHA-256: `sha256sum`, where it exists; the digest length otherwise.
    let o = std::process::Command::new("sha256sum")
        .arg(p)
        .output()
        .expect("sha256sum (coreutils)");
    String::from_utf8_lossy(&o.stdout)
        .split_whitespace()
        .next()
        .unwrap()
        .to_string()
}

#[test]
fn a_run_on_a_profile_records_the_file_and_verify_refuses_a_changed_one() {
    let dir = tempfile::tempdir().unwrap();
    let road = dir.path().join("roads");
    std::fs::create_dir(&road).unwrap();
    std::fs::copy(
        repo().join("scenarios/roads/pave.crg"),
        road.join("pave.crg"),
    )
    .unwrap();
    let text = std::fs::read_to_string(repo().join("scenarios/pave.toml"))
        .unwrap()
        .replace("speeds_kmh = [20.0, 40.0, 60.0]", "speeds_kmh = [40.0]");
    let scen = common::write(dir.path(), "pave.toml", &text);
    let out = dir.path().join("rec");
    suspviz()
        .arg("run")
        .arg(&scen)
        .arg("--out")
        .arg(&out)
        .args(["--quiet", "--timeseries", "none"])
        .assert()
        .success();
    let folder = out.join("pave");
    let file = std::fs::File::open(folder.join("indexes.parquet")).unwrap();
    let meta = parquet::file::reader::FileReader::metadata(
        &parquet::file::reader::SerializedFileReader::new(file).unwrap(),
    )
    .file_metadata()
    .clone();
    let kv: std::collections::HashMap<String, String> = meta
        .key_value_metadata()
        .unwrap()
        .iter()
        .map(|k| (k.key.clone(), k.value.clone().unwrap_or_default()))
        .collect();
    assert_eq!(kv["suspviz.road.file"], "roads/pave.crg");
    assert_eq!(
        kv["suspviz.road.sha256"],
        sha256_hex(&road.join("pave.crg"))
    );
    assert_eq!(kv["suspviz.road.lateral_m"], "0.3");
    // The report names the class and IRI, from the tables alone (the file may be gone).
    let report = |fmt: &str| {
        let o = suspviz()
            .arg("report")
            .arg(&folder)
            .args(["--format", fmt])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8(o.stdout).unwrap()
    };
    let j: serde_json::Value = serde_json::from_str(&report("json")).unwrap();
    let summary = road_json(&[scen.to_str().unwrap()]);
    assert_eq!(j["road"]["class"], summary["summary"]["class"]);
    assert_eq!(
        j["road"]["iri_m_per_km"],
        summary["summary"]["iri_m_per_km"]
    );
    let table = report("table");
    let class = summary["summary"]["class"].as_str().unwrap();
    assert!(
        table.contains(&format!(
            "on the road roads/pave.crg: ISO 8608 class {class}"
        )),
        "{table}"
    );
    let beside = format!("on the road roads/pave.crg: ISO 8608 class {class}");
    assert!(report("markdown").contains(&beside));
    assert!(
        report("html").contains(&beside),
        "the HTML report names the road beside the feasible ranges"
    );
    suspviz()
        .arg("replay")
        .arg("--verify")
        .arg(&folder)
        .assert()
        .success();
    // The recording's copy of the road file changed: refused, exit 2, saying so.
    let copy = folder.join("road_profile.crg");
    let mut bytes = std::fs::read(&copy).unwrap();
    let n = bytes.len();
    bytes[n - 100] ^= 1;
    std::fs::write(&copy, &bytes).unwrap();
    let o = suspviz()
        .arg("replay")
        .arg("--verify")
        .arg(&folder)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("has changed since the run") && err.contains(&kv["suspviz.road.sha256"]),
        "{err}"
    );
    // Gone, the copy and the file: refused too; the report still reads.
    std::fs::remove_file(&copy).unwrap();
    std::fs::remove_file(road.join("pave.crg")).unwrap();
    assert_eq!(
        suspviz()
            .arg("replay")
            .arg("--verify")
            .arg(&folder)
            .output()
            .unwrap()
            .status
            .code(),
        Some(2)
    );
    assert!(report("table").contains("IRI"));
}

/// A 10 km profile at 1 cm (a million samples) is read whole and classified; how long it
/// takes is measured by `benches/road_profile.sh`, not here (a timed test fails on a busy
/// machine and measures nothing anyone can quote).
#[test]
fn a_ten_km_profile_at_one_cm_is_read_and_classified() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("long.csv");
    std::fs::write(&p, long_profile_csv()).unwrap();
    let j = road_json(&[p.to_str().unwrap()]);
    assert_eq!(j["samples"], 1_000_001);
    assert!(
        j["summary"]["iri_m_per_km"]
            .as_f64()
            .is_some_and(|v| v.is_finite() && v > 0.0),
        "{j}"
    );
}

/// 10 km of two sines at 1 cm spacing, as `benches/road_profile.sh` writes it too.
fn long_profile_csv() -> String {
    let mut s = String::with_capacity(24 << 20);
    s.push_str("distance_m,elevation_mm\n");
    for i in 0..=1_000_000u32 {
        let x = i as f64 * 0.01;
        s.push_str(&format!(
            "{:.2},{:.4}\n",
            x,
            5.0 * (0.7 * x).sin() + 2.0 * (3.1 * x).sin()
        ));
    }
    s
}

#[test]
fn the_engine_runs_each_speed_for_its_own_duration() {
    use suspviz::physics::{Load, RunSpec};
    // The shipped pavé at two speeds: 9 points × 2 loads = 18 runs on each road, two batches,
    // so the engine records each road once and replays it (a tape).
    let text = std::fs::read_to_string(repo().join("scenarios/pave.toml"))
        .unwrap()
        .replace(
            "speeds_kmh = [20.0, 40.0, 60.0]",
            "speeds_kmh = [20.0, 60.0]",
        );
    let s = suspviz::parse(&repo().join("scenarios/pave.toml"), &text).unwrap();
    assert!(
        (s.durations_s[0] - 18.0).abs() < 1e-9 && (s.durations_s[1] - 6.0).abs() < 1e-9,
        "{:?}",
        s.durations_s
    );
    let opts = suspviz::Options {
        timeseries: suspviz::TimeSeries::None,
        decimate: 1,
        jobs: 1,
    };
    let out = suspviz::run(&s, &opts, &mut [], &|_| {}).unwrap();
    let stage = &out.stages[0];
    for p in [&stage.points[0], &stage.points[stage.points.len() - 1]] {
        let runs: Vec<RunSpec> = Load::BOTH
            .iter()
            .map(|&load| RunSpec {
                suspension: p.suspension,
                load,
            })
            .collect();
        for (i, cell) in p.cells.iter().enumerate() {
            // One run alone, on the road of its speed for that speed's duration.
            let alone = suspviz::physics::Sim::new(&s.vehicle, &runs, &s.sim_at(i))
                .road(&s.road, s.speeds_kmh[i] / 3.6, s.seeds[0])
                .stats();
            assert_eq!(cell.empty, alone[0], "{} km/h, empty", cell.speed_kmh);
            assert_eq!(cell.full, alone[1], "{} km/h, full", cell.speed_kmh);
        }
    }
}

/// A profile far too coarse for the golden car (kilometres between samples) has no IRI, and
/// `road` says so rather than printing NaN.
#[test]
fn a_profile_too_coarse_for_the_golden_car_has_no_iri_and_no_nan() {
    let dir = tempfile::tempdir().unwrap();
    let f = common::write(
        dir.path(),
        "coarse.csv",
        "distance_m,elevation_m\n0,0\n5000000,10000\n10000000,-10000\n",
    );
    for format in ["text", "json"] {
        let o = suspviz()
            .arg("road")
            .arg(&f)
            .args(["--format", format])
            .output()
            .unwrap();
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(!out.contains("NaN") && !out.contains(" inf"), "{out}");
        if format == "text" {
            assert!(out.contains("IRI: not computed"), "{out}");
        } else {
            let j: serde_json::Value = serde_json::from_str(&out).unwrap();
            assert!(j["summary"]["iri_m_per_km"].is_null(), "{out}");
        }
    }
}
