//! Recordings that move. A run on a profile road keeps a copy of its road file in the
//! recording folder, so `replay --verify` re-simulates from that copy wherever the folder
//! goes, the original file gone (or replaced); a copy that is not the file the run read is
//! refused with exit code 2, naming the file, the recorded SHA-256 and the one found.

use std::path::{Path, PathBuf};

mod common;

use common::suspviz;

/// A rough 120 m profile at 5 cm (wavelengths 0.5–20 m, random phases from `seed`), as CSV.
fn write_road(path: &Path, seed: u64) {
    let mut rng = common::Rng(seed);
    let waves: Vec<(f64, f64, f64)> = (0..24)
        .map(|i| {
            let wavelength = 20.0 * 0.85f64.powi(i);
            let amplitude = 0.004 * (wavelength / 20.0).sqrt();
            (wavelength, amplitude, std::f64::consts::TAU * rng.uniform())
        })
        .collect();
    let mut csv = String::from("distance_m,elevation_mm\n");
    for i in 0..=2400 {
        let x = i as f64 * 0.05;
        let z: f64 = waves
            .iter()
            .map(|(l, a, phase)| a * (std::f64::consts::TAU * x / l + phase).sin())
            .sum();
        csv.push_str(&format!("{x:.2},{:.4}\n", z * 1e3));
    }
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, csv).unwrap();
}

const NAME: &str = "moved";

/// A small three-stage matching on the road file `roads/rough.csv` beside it.
fn write_scenario(dir: &Path) -> PathBuf {
    let text = format!(
        "name = \"{NAME}\"
{}
[limits]
travel_mm = 150.0

[initial]
full_load_frequency_hz = 1.8
damping_ratio = 0.4136

[road]
kind = \"profile\"
file = \"roads/rough.csv\"

[run]
speeds_kmh = [36.0, 54.0]
dt_s = 0.001
warmup_s = 1.0

[matching]
stiffness_coefficients = [0.8, 1.0, 1.2]
damping_coefficients = [0.8, 1.0, 1.2]
ratios = [1.0, 2.0]
",
        common::VEHICLE
    );
    common::write(dir, "moved.toml", &text)
}

/// Runs the scenario in `dir` (its road written there) and returns the recording folder.
fn record(dir: &Path) -> PathBuf {
    write_road(&dir.join("roads/rough.csv"), 7);
    let scenario = write_scenario(dir);
    let out = dir.join("rec");
    suspviz()
        .arg("run")
        .arg(&scenario)
        .arg("--out")
        .arg(&out)
        .args(["--quiet", "--timeseries", "none"])
        .assert()
        .success();
    out.join(NAME)
}

/// An independent SHA-256 (`sha256sum`, coreutils).
fn sha256_hex(p: &Path) -> String {
    let o = std::process::Command::new("sha256sum")
        .arg(p)
        .output()
        .expect("sha256sum (coreutils)");
    assert!(o.status.success(), "sha256sum {}", p.display());
    String::from_utf8_lossy(&o.stdout)
        .split_whitespace()
        .next()
        .unwrap()
        .to_string()
}

/// The SHA-256 of the road file that `indexes.parquet` records.
fn recorded_sha256(folder: &Path) -> String {
    let file = std::fs::File::open(folder.join("indexes.parquet")).unwrap();
    let reader = parquet::file::reader::SerializedFileReader::new(file).unwrap();
    let meta = parquet::file::reader::FileReader::metadata(&reader).file_metadata();
    meta.key_value_metadata()
        .unwrap()
        .iter()
        .find(|k| k.key == "suspviz.road.sha256")
        .and_then(|k| k.value.clone())
        .expect("suspviz.road.sha256 in the metadata")
}

/// Moves the recording folder into a fresh temporary folder, and returns both.
fn moved(folder: &Path) -> (tempfile::TempDir, PathBuf) {
    let elsewhere = tempfile::tempdir().unwrap();
    let to = elsewhere.path().join(NAME);
    std::fs::rename(folder, &to).unwrap();
    (elsewhere, to)
}

fn verify(folder: &Path) -> std::process::Output {
    suspviz()
        .arg("replay")
        .arg("--verify")
        .arg(folder)
        .output()
        .unwrap()
}

#[test]
fn a_moved_recording_verifies_from_its_own_copy_of_the_road() {
    let dir = tempfile::tempdir().unwrap();
    let folder = record(dir.path());
    let original = dir.path().join("roads/rough.csv");
    let copy = folder.join("road_profile.csv");
    assert_eq!(
        std::fs::read(&copy).unwrap(),
        std::fs::read(&original).unwrap(),
        "the recording keeps the road file byte for byte"
    );
    assert_eq!(recorded_sha256(&folder), sha256_hex(&original));

    let (_elsewhere, folder) = moved(&folder);
    std::fs::remove_file(&original).unwrap();
    let o = verify(&folder);
    let (out, err) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert!(o.status.success(), "{err}");
    let rows: usize = out
        .strip_prefix("verified: ")
        .and_then(|r| r.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no row count in {out:?}"));
    // 8 points (3 + 3 + 2) × 2 speeds × 1 seed.
    assert_eq!(rows, 16, "{out}");

    // Another road where the original was: the copy is what is read, not the path.
    write_road(&original, 8);
    assert_ne!(sha256_hex(&original), recorded_sha256(&folder));
    let o = verify(&folder);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn a_tampered_road_copy_is_refused_with_both_hashes() {
    let dir = tempfile::tempdir().unwrap();
    let folder = record(dir.path());
    let (_elsewhere, folder) = moved(&folder);
    let recorded = recorded_sha256(&folder);
    // One elevation changed by a hundredth of a millimetre: still a valid profile.
    let copy = folder.join("road_profile.csv");
    let text = std::fs::read_to_string(&copy).unwrap();
    let line = text.lines().nth(100).unwrap().to_owned();
    let (x, z) = line.split_once(',').unwrap();
    let z: f64 = z.parse().unwrap();
    let tampered = text.replacen(&line, &format!("{x},{:.4}", z + 0.01), 1);
    assert_ne!(tampered, text);
    std::fs::write(&copy, tampered).unwrap();
    let found = sha256_hex(&copy);
    assert_ne!(found, recorded);

    let o = verify(&folder);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("road_profile.csv") && err.contains(&recorded) && err.contains(&found),
        "the error names the copy, the recorded and the found SHA-256: {err}"
    );
    assert!(!String::from_utf8_lossy(&o.stdout).contains("verified"));
    // The original file is still where the run read it: a bad copy is refused all the same,
    // not passed over for it.
    assert_eq!(sha256_hex(&dir.path().join("roads/rough.csv")), recorded);
}
