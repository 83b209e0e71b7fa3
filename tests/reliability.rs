//! Reliability of `suspviz run` and `check`, end to end on the binary:
//!
//! 1. every file of the bad-scenario corpus (`tests/bad_scenarios/`) is refused with exit code
//!    2 and one clear message (file:line:column, key, value), no panic, no output folder;
//! 2. runs killed by SIGINT, SIGTERM and SIGKILL at random moments never leave a partial
//!    recording, and an unwritable destination is refused without writing anything;
//! 3. the outputs are byte-identical whatever `--jobs` and from one run to the next;
//! 4. an existing recording is never overwritten without `--force`.
//!
//! The kill moments are random; the seed is printed and can be set with `SUSPVIZ_KILL_SEED`.

use std::collections::BTreeMap;
use std::hash::Hasher;
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Output, Stdio};
use std::time::{Duration, Instant, SystemTime};

use assert_cmd::cargo::CommandCargoExt;

mod common;

use common::suspviz;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn corpus() -> PathBuf {
    repo().join("tests/bad_scenarios")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

// ---------------------------------------------------------------------------------------
// 1. The bad-scenario corpus

/// One corpus file: the valid base it was copied from (`valid/BASE.toml`), the key the error
/// must name (`""`: none), the line it must point at (0: no place in the file) and words the
/// message must contain (the offending value, where there is one).
struct Case {
    file: &'static str,
    base: Option<&'static str>,
    key: &'static str,
    line: usize,
    mentions: &'static [&'static str],
}

const fn case(
    file: &'static str,
    base: &'static str,
    key: &'static str,
    line: usize,
    mentions: &'static [&'static str],
) -> Case {
    Case {
        file,
        base: if base.is_empty() { None } else { Some(base) },
        key,
        line,
        mentions,
    }
}

#[rustfmt::skip]
const CASES: &[Case] = &[
    // Not TOML.
    case("syntax_error_missing_value.toml", "random", "limits.travel_mm", 13, &["no value after `=`"]),
    case("syntax_error_unclosed_table_header.toml", "random", "limits", 12, &["unclosed table", "[limits"]),
    case("syntax_error_unclosed_string.toml", "random", "road.grade", 21, &["\"C"]),
    case("syntax_error_duplicate_key.toml", "random", "limits.travel_mm", 14, &["duplicate key", "travel_mm = 120.0"]),
    // Keys that do not exist.
    case("unknown_key_top_level.toml", "random", "colour", 3, &["unknown field `colour`"]),
    case("unknown_key_in_vehicle.toml", "random", "vehicle.wheelbase_m", 11, &["unknown field `wheelbase_m`"]),
    case("unknown_key_misspelt_in_run.toml", "random", "run.dt", 26, &["unknown field `dt`", "dt_s"]),
    case("unknown_key_in_range.toml", "random", "matching.ratios.stop", 32, &["unknown field `stop`"]),
    case("unknown_key_in_segment.toml", "hybrid", "road.segments[0].speed_kmh", 17, &["unknown field `speed_kmh`"]),
    // Wrong types.
    case("wrong_type_string_for_number.toml", "random", "limits.travel_mm", 13, &["\"150\"", "expected a number"]),
    case("wrong_type_list_for_number.toml", "random", "run.dt_s", 26, &["list", "expected a number"]),
    case("wrong_type_number_for_list.toml", "random", "run.speeds_kmh", 25, &["10.0", "expected a list"]),
    case("wrong_type_string_in_list.toml", "random", "run.speeds_kmh[1]", 25, &["\"fast\""]),
    case("wrong_type_negative_seed.toml", "random", "run.seeds[1]", 27, &["-2"]),
    case("wrong_type_table_for_section.toml", "random", "limits", 4, &["150.0", "[limits] table"]),
    // Missing sections and keys.
    case("missing_section_limits.toml", "random", "limits", 1, &["missing section", "[limits]"]),
    case("missing_section_road.toml", "random", "road", 1, &["missing section", "[road]"]),
    case("missing_key_name.toml", "random", "name", 1, &["missing key `name`"]),
    case("two_axle_rear_load_below_unsprung.toml", "two_axle", "vehicle.empty.rear_axle_load_kg", 11, &["1200", "unsprung"]),
    case("two_axle_seat_heavier_than_body.toml", "two_axle", "seat.mass_kg", 31, &["6000", "body"]),
    case("two_axle_travel_in_limits.toml", "two_axle", "limits.travel_mm", 37, &["150", "axle.front.travel_mm"]),
    case("two_axle_negative_rear_stiffness.toml", "two_axle", "design.rear.stiffness_n_per_mm", 52, &["-700"]),
    case("two_axle_nan_radius_of_gyration.toml", "two_axle", "vehicle.full.pitch_radius_of_gyration_m", 17, &["NaN"]),
    case("two_axle_matching_axle_twice.toml", "two_axle_matching", "matching.axles", 52, &["[\"rear\", \"rear\"]", "both axles once"]),
    case("two_axle_matching_missing_front_frequency.toml", "two_axle_matching", "initial.front_frequency_hz", 46, &["missing", "front axle"]),
    case("two_axle_matching_two_damping_ratios.toml", "two_axle_matching", "initial.front_damping_ratio", 50, &["0.3", "0.4136"]),
    case("two_axle_matching_one_damping_ratio.toml", "two_axle_matching", "initial.rear_damping_ratio", 46, &["front_damping_ratio = 0.3", "rear axle needs its own"]),
    case("two_axle_map_unknown_parameter.toml", "two_axle_map", "map.x", 52, &["front_stifness", "front_stiffness"]),
    case("two_axle_map_mapped_parameter_given.toml", "two_axle_map", "map.rear_stiffness", 56, &["1.1", "mapped"]),
    case("missing_key_unsprung_mass.toml", "random", "vehicle.unsprung_mass_kg", 5, &["missing key", "[vehicle]"]),
    case("missing_key_road_kind.toml", "random", "road.kind", 19, &["missing key", "[road]"]),
    case("missing_key_road_grade.toml", "random", "road.grade", 19, &["missing", "random"]),
    case("missing_key_pulse_length.toml", "single_pulse", "road.length_m", 14, &["missing", "single_pulse"]),
    // Not finite.
    case("nan_sprung_mass.toml", "random", "vehicle.sprung_mass_empty_kg", 6, &["NaN"]),
    case("nan_speed.toml", "random", "run.speeds_kmh[1]", 25, &["NaN"]),
    // Finite, but so large that what is computed from them would overflow into NaN.
    case("speed_beyond_any_vehicle.toml", "random", "run.speeds_kmh[1]", 25, &["1e308", "500 km/h"]),
    case("pulse_height_beyond_any_obstacle.toml", "single_pulse", "road.height_mm", 17, &["1e308", "1000 mm"]),
    case("damping_ratio_beyond_critical.toml", "random", "initial.damping_ratio", 17, &["1e300", "at most 10"]),
    case("two_axle_seat_off_the_body.toml", "two_axle", "seat.x_from_front_axle_m", 30, &["1e300", "not on the body"]),
    case("two_axle_rear_never_meets_the_road.toml", "two_axle", "road.duration_s", 41, &["2 km/h", "5 s", "flat road"]),
    case("two_axle_layout_misspelt.toml", "two_axle", "vehicle.layout", 6, &["\"two-axle\" is not a layout", "two_axle"]),
    case("two_axle_matching_damping_ratio_beyond_critical.toml", "two_axle_matching", "initial.damping_ratio", 49, &["1e300", "at most 10"]),
    case("inf_travel.toml", "random", "limits.travel_mm", 13, &["inf is not a finite number"]),
    case("inf_duration.toml", "random", "road.duration_s", 22, &["inf is not a finite number"]),
    case("negative_inf_tire_stiffness.toml", "random", "vehicle.tire_stiffness_n_per_mm", 9, &["-inf"]),
    // Masses.
    case("negative_sprung_mass.toml", "random", "vehicle.sprung_mass_full_kg", 7, &["-4200"]),
    case("negative_unsprung_mass.toml", "random", "vehicle.unsprung_mass_kg", 8, &["-450"]),
    case("zero_sprung_mass.toml", "random", "vehicle.sprung_mass_empty_kg", 6, &["0 is not allowed"]),
    case("zero_unsprung_mass.toml", "random", "vehicle.unsprung_mass_kg", 8, &["0 is not allowed"]),
    case("full_mass_below_empty.toml", "random", "vehicle.sprung_mass_full_kg", 7, &["1400", "1500"]),
    // Stiffness and damping.
    case("negative_tire_stiffness.toml", "random", "vehicle.tire_stiffness_n_per_mm", 9, &["-1800"]),
    case("zero_tire_stiffness.toml", "random", "vehicle.tire_stiffness_n_per_mm", 9, &["0 is not allowed"]),
    case("negative_tire_damping.toml", "random", "vehicle.tire_damping_ns_per_mm", 10, &["-2"]),
    case("negative_design_tension_damping.toml", "design", "design.tension_damping_ns_per_mm", 26, &["-40"]),
    case("negative_design_compression_damping.toml", "design", "design.compression_damping_ns_per_mm", 27, &["-20"]),
    case("zero_design_stiffness.toml", "design", "design.stiffness_n_per_mm", 25, &["0 is not allowed"]),
    // Time.
    case("zero_dt.toml", "random", "run.dt_s", 26, &["0 is not allowed"]),
    case("negative_dt.toml", "random", "run.dt_s", 26, &["-0.001"]),
    case("dt_over_limit.toml", "random", "run.dt_s", 26, &["0.5 s"]),
    case("dt_too_coarse_for_wheel_hop.toml", "random", "run.dt_s", 26, &["0.005", "wheel-hop"]),
    // Too many steps: the road's duration where even the coarsest step makes too many, else the step.
    case("road_too_long_for_any_step.toml", "random", "road.duration_s", 22, &["1000000000000 s", "1.000e15 steps", "at most 10000000 s"]),
    case("dt_too_fine_for_the_road.toml", "random", "run.dt_s", 26, &["0.000000001 s over 10 s", "1.000e10 steps", "dt_s >= 0.00000001 s"]),
    case("zero_duration.toml", "random", "road.duration_s", 22, &["0 is not allowed"]),
    case("negative_duration.toml", "random", "road.duration_s", 22, &["-10"]),
    case("negative_segment_duration.toml", "hybrid", "road.segments[1].duration_s", 18, &["-5"]),
    case("negative_warmup.toml", "random", "run.warmup_s", 27, &["-1"]),
    case("warmup_longer_than_duration.toml", "random", "run.warmup_s", 27, &["12 s", "10 s"]),
    case("warmup_within_a_step_of_the_end.toml", "random", "run.warmup_s", 27, &["9.9995 s", "0 step(s)", "at least two"]),
    // Lists and grids.
    case("empty_speed_list.toml", "random", "run.speeds_kmh", 25, &["empty"]),
    case("empty_seed_list.toml", "random", "run.seeds", 27, &["empty"]),
    case("empty_ratio_list.toml", "random", "matching.ratios", 32, &["empty"]),
    case("negative_speed.toml", "random", "run.speeds_kmh[1]", 25, &["-20"]),
    case("negative_coefficient.toml", "hybrid", "matching.stiffness_coefficients[1]", 25, &["-1"]),
    case("reversed_range.toml", "random", "matching.stiffness_coefficients.to", 30, &["to = 0.5", "from = 1.5"]),
    case("zero_step.toml", "random", "matching.damping_coefficients.step", 31, &["0 is not allowed"]),
    case("negative_step.toml", "random", "matching.damping_coefficients.step", 31, &["-0.5"]),
    case("range_too_many_points.toml", "random", "matching.damping_coefficients.step", 31, &["1000001 points"]),
    case("duplicate_speeds.toml", "random", "run.speeds_kmh[2]", 25, &["10 km/h appears twice"]),
    case("duplicate_seeds.toml", "random", "run.seeds[2]", 27, &["seed 2 appears twice"]),
    case("duplicate_ratios.toml", "random", "matching.ratios[2]", 32, &["1 appears twice"]),
    case("all_weights_zero.toml", "random", "matching.weights", 33, &["all weights are 0"]),
    // Roads.
    case("unknown_grade.toml", "random", "road.grade", 21, &["`Z`"]),
    case("unknown_grade_in_segment.toml", "hybrid", "road.segments[1].grade", 18, &["`c`"]),
    case("unknown_road_kind.toml", "random", "road.kind", 20, &["`cobblestone`"]),
    case("unknown_pulse_shape.toml", "single_pulse", "road.shape", 16, &["`square`"]),
    case("hybrid_empty_segments.toml", "hybrid", "road.segments", 16, &["at least one segment"]),
    case("hybrid_missing_segments.toml", "hybrid", "road.segments", 14, &["missing", "hybrid"]),
    case("key_not_for_road_kind.toml", "random", "road.wavelength_m", 23, &["does not apply", "random"]),
    case("duration_on_hybrid_road.toml", "hybrid", "road.duration_s", 16, &["does not apply", "hybrid"]),
    case("pulse_longer_than_road.toml", "single_pulse", "road.length_m", 18, &["10 m", "8.3 m"]),
    case("pulse_spacing_shorter_than_pulse.toml", "pulse_train", "road.spacing_m", 20, &["0.2 m", "0.3 m"]),
    case("pulse_zero_height.toml", "single_pulse", "road.height_mm", 17, &["0 mm"]),
    case("pulse_train_zero_count.toml", "pulse_train", "road.count", 21, &["0 pulses"]),
    case("contact_length_negative.toml", "random", "road.contact_length_m", 23, &["-0.25", ">= 0"]),
    case("contact_length_nan.toml", "random", "road.contact_length_m", 23, &["NaN"]),
    case("contact_length_too_short.toml", "random", "road.contact_length_m", 23, &["0.005 m", "20 km/h", "0.0111 m"]),
    // The plan.
    case("plan_over_size_cap.toml", "random", "run.max_runs", 28, &["64 runs", "cap of 10"]),
    case("zero_max_runs.toml", "random", "run.max_runs", 28, &["0 is not allowed"]),
    case("both_matching_and_design.toml", "design", "design", 29, &["[matching] or [design], not both"]),
    case("map_same_parameter_on_both_axes.toml", "map", "map.y", 37, &["\"stiffness\"", "two different parameters"]),
    case("map_value_for_a_mapped_parameter.toml", "map", "map.stiffness", 40, &["stiffness = 1.2", "is mapped"]),
    case("map_feasible_share_with_matching.toml", "map", "map.feasible_share", 40, &["0.9", "in [matching] only"]),
    case("map_unknown_parameter.toml", "map", "map.x", 36, &["`travel`", "stiffness"]),
    case("feasible_share_over_one.toml", "map", "matching.feasible_share", 33, &["1.5 is not allowed"]),
    case("neither_matching_nor_design.toml", "design", "matching", 1, &["[matching]", "[design]"]),
    case("bad_name.toml", "random", "name", 2, &["\"../escape\""]),
    case("empty_name.toml", "random", "name", 2, &["\"\" is not allowed"]),
    // The corner's elements (docs/model.md §8).
    case("bump_stop_force_not_monotonic.toml", "random", "bump_stop.force_n[2]", 36, &["[20, 3000]", "not monotonic"]),
    case("bump_stop_clearance_below_static_deflection.toml", "random", "bump_stop.clearance_mm", 35, &["120 mm", "153.4 mm", "static deflection at full load"]),
    case("rebound_stop_table_not_from_zero.toml", "random", "rebound_stop.force_n[0]", 36, &["[1, 0]", "[0.0, 0.0]"]),
    case("damper_negative_knee.toml", "random", "damper.knee_velocity_m_s", 35, &["-0.15"]),
    case("spring_unknown_kind.toml", "random", "spring.kind", 35, &["`hydropneumatic`", "levelled"]),
    case("tire_unknown_key.toml", "random", "tire.lift_of", 35, &["unknown field `lift_of`", "lift_off"]),
    case("limit_bump_force_without_bump_stop.toml", "random", "limits.bump_stop_force_n", 14, &["20000 N", "no [bump_stop]"]),
    // Not a scenario file at all.
    case("empty_file.toml", "", "", 1, &["empty"]),
    case("only_comments.toml", "", "name", 1, &["missing key `name`"]),
    case("non_utf8.toml", "random", "description", 3, &["not UTF-8", "0xe9"]),
    case("directory_instead_of_file.toml", "", "", 0, &["is a directory"]),
    case("does_not_exist.toml", "", "", 0, &["cannot read"]),
];

/// Lines in one text and not the other (a longest-common-subsequence diff).
fn changed_lines(a: &str, b: &str) -> usize {
    let (a, b): (Vec<&str>, Vec<&str>) = (a.lines().collect(), b.lines().collect());
    let mut lcs = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for i in (0..a.len()).rev() {
        for j in (0..b.len()).rev() {
            lcs[i][j] = if a[i] == b[j] {
                lcs[i + 1][j + 1] + 1
            } else {
                lcs[i + 1][j].max(lcs[i][j + 1])
            };
        }
    }
    a.len() + b.len() - 2 * lcs[0][0]
}

#[test]
fn the_corpus_is_the_table_and_each_file_is_a_base_with_one_defect() {
    let mut on_disk: Vec<String> = std::fs::read_dir(corpus())
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n != "valid" && n != "README.md" && !n.starts_with('.'))
        .collect();
    on_disk.sort();
    let mut in_table: Vec<String> = CASES
        .iter()
        .filter(|c| c.file != "does_not_exist.toml")
        .map(|c| c.file.to_owned())
        .collect();
    in_table.sort();
    assert_eq!(on_disk, in_table, "tests/bad_scenarios/ and CASES differ");
    assert!(!corpus().join("does_not_exist.toml").exists());
    assert!(corpus().join("directory_instead_of_file.toml").is_dir());
    let raw = std::fs::read(corpus().join("non_utf8.toml")).unwrap();
    assert!(
        String::from_utf8(raw).is_err(),
        "non_utf8.toml became UTF-8: restore its 0xe9 bytes"
    );

    // The bases are valid, so each file's defect is the only reason it fails.
    let bases: Vec<PathBuf> = std::fs::read_dir(corpus().join("valid"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .collect();
    assert!(bases.len() >= 5);
    let o = suspviz().arg("check").args(&bases).output().unwrap();
    assert!(
        o.status.success(),
        "a base in valid/ is invalid:\n{}",
        text(&o.stderr)
    );
    for c in CASES {
        if let Some(base) = c.base {
            let base_text =
                std::fs::read_to_string(corpus().join("valid").join(format!("{base}.toml")))
                    .unwrap();
            let mine = text(&std::fs::read(corpus().join(c.file)).unwrap());
            let n = changed_lines(&base_text, &mine);
            assert!(
                (1..=6).contains(&n),
                "{} differs from valid/{base}.toml by {n} lines: one defect expected",
                c.file
            );
        }
    }
}

/// Checks one refusal: exit 2, one line `error: ...` with the place, key and words.
fn assert_refused(c: &Case, path: &Path, what: &str, o: &Output) -> Result<(), String> {
    let err = text(&o.stderr);
    let ctx = || format!("{what} {}: stderr {err:?}", c.file);
    if err.contains("panicked") {
        return Err(format!("panic: {}", ctx()));
    }
    if o.status.code() != Some(2) {
        return Err(format!("exit {:?}, expected 2: {}", o.status.code(), ctx()));
    }
    let lines: Vec<&str> = err.lines().collect();
    if lines.len() != 1 || !lines[0].starts_with("error: ") {
        return Err(format!(
            "expected one line starting with `error: `: {}",
            ctx()
        ));
    }
    let line = lines[0];
    let shown = path.display().to_string();
    let Some(at) = line.find(&shown) else {
        return Err(format!("the file path {shown} is not named: {}", ctx()));
    };
    let after = &line[at + shown.len()..];
    if c.line == 0 {
        if !after.starts_with(": ") {
            return Err(format!("expected no place after the path: {}", ctx()));
        }
    } else {
        let prefix = format!(":{}:", c.line);
        let column_ok = after
            .strip_prefix(&prefix)
            .and_then(|r| r.split_once(": "))
            .is_some_and(|(col, _)| col.parse::<usize>().is_ok_and(|n| n >= 1));
        if !column_ok {
            return Err(format!("expected `{shown}:{}:COLUMN: `: {}", c.line, ctx()));
        }
    }
    if !c.key.is_empty() && !line.contains(&format!(": {}: ", c.key)) {
        return Err(format!("key `{}` not named: {}", c.key, ctx()));
    }
    for m in c.mentions {
        if !line.contains(m) {
            return Err(format!("{m:?} not in the message: {}", ctx()));
        }
    }
    Ok(())
}

/// Runs `args FILE` on every case from a scratch folder; collects every failure.
fn refuse_all(args: &[&str], with_out: bool) {
    let mut failures = Vec::new();
    for c in CASES {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("out");
        let path = corpus().join(c.file);
        let mut cmd = suspviz();
        cmd.current_dir(tmp.path()).args(args).arg(&path);
        if with_out {
            cmd.arg("--out").arg(&out);
        }
        let o = cmd.output().unwrap();
        let what = args.join(" ");
        if let Err(f) = assert_refused(c, &path, &what, &o) {
            failures.push(f);
        }
        let left: Vec<_> = std::fs::read_dir(tmp.path())
            .unwrap()
            .flatten()
            .map(|e| e.file_name())
            .collect();
        if out.exists() || !left.is_empty() {
            failures.push(format!(
                "{what} {}: wrote {left:?} for a bad scenario",
                c.file
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        CASES.len(),
        failures.join("\n")
    );
}

#[test]
fn run_refuses_every_bad_scenario_with_one_clear_message() {
    refuse_all(&["run", "-q"], true);
}

#[test]
fn check_refuses_every_bad_scenario_with_one_clear_message() {
    refuse_all(&["check"], false);
}

// ---------------------------------------------------------------------------------------
// Recordings on disk

/// Each file of a folder (recursively): size, content hash, modification time.
type Snapshot = BTreeMap<String, (u64, u64, SystemTime)>;

fn snapshot(dir: &Path) -> Snapshot {
    fn walk(root: &Path, dir: &Path, out: &mut Snapshot) {
        for e in std::fs::read_dir(dir).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                let bytes = std::fs::read(&p).unwrap();
                let mut h = std::hash::DefaultHasher::new();
                h.write(&bytes);
                let mtime = e.metadata().unwrap().modified().unwrap();
                out.insert(
                    p.strip_prefix(root).unwrap().display().to_string(),
                    (bytes.len() as u64, h.finish(), mtime),
                );
            }
        }
    }
    let mut out = Snapshot::new();
    walk(dir, dir, &mut out);
    out
}

/// What two complete recordings of one scenario share: the same files, the same bytes in
/// the tables and the stored scenario (the Rerun `.rrd` files carry a recording id and
/// times, so only their presence counts), whatever their modification times.
fn contents(s: &Snapshot) -> BTreeMap<String, Option<(u64, u64)>> {
    s.iter()
        .map(|(k, v)| {
            let deterministic = k.ends_with(".parquet") || k.ends_with(".toml");
            assert!(v.0 > 0, "{k} is empty");
            (k.clone(), deterministic.then_some((v.0, v.1)))
        })
        .collect()
}

/// The names in a folder, sorted; none if it does not exist.
fn names_in(dir: &Path) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut v: Vec<String> = entries
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// `scenarios/NAME.toml` with `duration_s = 120.0` (or the file's own) replaced, in `dir`.
fn scenario_with_duration(dir: &Path, name: &str, duration_s: Option<f64>) -> PathBuf {
    let mut t =
        std::fs::read_to_string(repo().join("scenarios").join(format!("{name}.toml"))).unwrap();
    if let Some(d) = duration_s {
        let line = t
            .lines()
            .find(|l| l.trim_start().starts_with("duration_s ="))
            .expect("a duration_s line")
            .to_owned();
        t = t.replace(&line, &format!("duration_s = {d:.1}"));
    }
    common::write(dir, &format!("{name}.toml"), &t)
}

fn run_ok(file: &Path, out: &Path, extra: &[&str]) {
    let o = suspviz()
        .arg("run")
        .arg(file)
        .arg("--out")
        .arg(out)
        .arg("-q")
        .args(extra)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "run {} failed: {}",
        file.display(),
        text(&o.stderr)
    );
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap().flatten() {
        std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
    }
}

// ---------------------------------------------------------------------------------------
// 2. Atomic outputs

/// xorshift64*: the kill moments, reproducible from the printed seed.
struct Rng(u64);

impl Rng {
    fn next_f64(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `kill -SIGNAL PID`. The process may have exited just before: that is a run that beat the
/// signal, checked by the caller, so the outcome of `kill` itself does not matter.
fn send(pid: u32, signal: &str) {
    std::process::Command::new("kill")
        .arg(format!("-{signal}"))
        .arg(pid.to_string())
        .status()
        .expect("the kill binary");
}

#[test]
fn killed_runs_never_leave_a_partial_recording() {
    let tmp = tempfile::tempdir().unwrap();
    // A real scenario, long enough that a run takes about a second on one core.
    let mut duration: f64 = 60.0;
    let mut file;
    let reference_out = tmp.path().join("reference");
    let mut took;
    let mut tries = 0;
    loop {
        file = scenario_with_duration(tmp.path(), "c_grade", Some(duration));
        let _ = std::fs::remove_dir_all(&reference_out);
        let t0 = Instant::now();
        run_ok(&file, &reference_out, &["--jobs", "1"]);
        took = t0.elapsed();
        tries += 1;
        if (0.5..1.5).contains(&took.as_secs_f64()) || tries == 3 {
            break;
        }
        duration = (duration / took.as_secs_f64()).clamp(10.0, 2000.0).round();
    }
    let reference = contents(&snapshot(&reference_out.join("c_grade")));
    assert!(reference.len() >= 4, "reference recording: {reference:?}");

    let seed = std::env::var("SUSPVIZ_KILL_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| {
            SystemTime::now()
                .duration_since(SystemTime::UNIX_EPOCH)
                .unwrap()
                .as_nanos() as u64
                | 1
        });
    eprintln!(
        "kill moments from SUSPVIZ_KILL_SEED={seed}; one run takes {took:?} ({duration} s of road)"
    );
    let mut rng = Rng(seed);

    // Three kills per signal and mode; up to three more while none has landed mid-run (a
    // loaded machine makes the calibration above too long, so each miss shortens it).
    for signal in ["INT", "TERM", "KILL"] {
        for force in [false, true] {
            let mut interrupted = 0;
            for round in 0..6 {
                if round >= 3 && interrupted > 0 {
                    break;
                }
                let out = tmp.path().join(format!("{signal}-{round}-{force}"));
                let dest = out.join("c_grade");
                // With --force the destination holds an earlier, complete recording; a marker
                // file tells it apart from the (identical) new one.
                let before = force.then(|| {
                    copy_dir(&reference_out.join("c_grade"), &dest);
                    std::fs::write(dest.join("MARKER"), "previous recording").unwrap();
                    snapshot(&dest)
                });
                let fraction = 0.1 + 0.8 * rng.next_f64();
                let mut cmd = std::process::Command::cargo_bin("suspviz").unwrap();
                cmd.arg("run")
                    .arg(&file)
                    .arg("--out")
                    .arg(&out)
                    .args(["-q", "--jobs", "1"]);
                if force {
                    cmd.arg("--force");
                }
                let child = cmd
                    .stdout(Stdio::null())
                    .stderr(Stdio::piped())
                    .spawn()
                    .unwrap();
                let pid = child.id();
                std::thread::sleep(took.mul_f64(fraction));
                send(pid, signal);
                let o = child.wait_with_output().unwrap();
                let err = text(&o.stderr);
                let what = format!(
                    "SIG{signal} after {:.0}% of a run (round {round}, --force {force}): status {:?}, stderr {err:?}",
                    fraction * 100.0,
                    o.status
                );
                assert!(!err.contains("panicked"), "{what}");

                let completed = o.status.success();
                if completed {
                    // The run beat the signal: then its recording is complete.
                    assert_eq!(contents(&snapshot(&dest)), reference, "{what}");
                    took = took.mul_f64(0.7);
                } else {
                    interrupted += 1;
                    // SIGINT and SIGTERM are handled (exit 128 + signal, saying so), except in
                    // the first milliseconds, before the handler is installed and before
                    // anything is written: then the signal ends the process itself.
                    let number = match signal {
                        "INT" => 2,
                        "TERM" => 15,
                        _ => 9,
                    };
                    let handled =
                        o.status.code() == Some(128 + number) && err.contains("interrupted");
                    let before_handler = o.status.signal() == Some(number) && err.is_empty();
                    match signal {
                        "KILL" => assert_eq!(o.status.signal(), Some(9), "{what}"),
                        _ => assert!(handled || before_handler, "{what}"),
                    }
                    // A SIGKILL can land after the new recording is in place (its commit is
                    // one rename, and the process still has to remove the old one and exit):
                    // then the destination holds the new recording, complete.
                    let replaced = signal == "KILL"
                        && dest.is_dir()
                        && contents(&snapshot(&dest)) == reference;
                    match &before {
                        None => assert!(
                            !dest.exists() || replaced,
                            "a partial recording is left: {:?}; {what}",
                            names_in(&dest)
                        ),
                        Some(b) => {
                            assert!(
                                dest.is_dir(),
                                "the previous recording is gone: {:?}; {what}",
                                names_in(&out)
                            );
                            assert!(
                                replaced || snapshot(&dest) == *b,
                                "the previous recording changed, and is not the new one: {:?}; {what}",
                                names_in(&dest)
                            );
                        }
                    }
                }
                // Leftovers: none, except the killed process's own temporary folder.
                let left: Vec<String> = names_in(&out)
                    .into_iter()
                    .filter(|n| n != "c_grade")
                    .collect();
                let allowed = format!(".c_grade.tmp-{pid}");
                if signal == "KILL" && !completed {
                    assert!(
                        left.iter().all(|n| *n == allowed),
                        "left {left:?} (only {allowed} allowed); {what}"
                    );
                    // The next run succeeds and cleans up.
                    run_ok(&file, &out, &["--jobs", "1", "--force"]);
                    assert_eq!(
                        contents(&snapshot(&dest)),
                        reference,
                        "the run after SIGKILL; {what}"
                    );
                    assert_eq!(
                        names_in(&out),
                        ["c_grade"],
                        "the run after SIGKILL did not clean up; {what}"
                    );
                } else {
                    assert!(left.is_empty(), "left {left:?}; {what}");
                }
            }
            assert!(
                interrupted > 0,
                "SIG{signal}, --force {force}: every run finished before the signal: nothing was tested"
            );
        }
    }
}

/// Makes a folder unwritable, even for root (`chattr +i`), and undoes it on drop.
struct ReadOnly(PathBuf);

impl ReadOnly {
    fn new(dir: &Path) -> Option<Self> {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(dir, std::fs::Permissions::from_mode(0o555)).unwrap();
        let me = Self(dir.to_owned());
        let writable = || {
            let probe = dir.join("probe");
            let ok = std::fs::create_dir(&probe).is_ok();
            let _ = std::fs::remove_dir(&probe);
            ok
        };
        if !writable() {
            return Some(me);
        }
        // Root ignores modes: make it immutable instead.
        let _ = std::process::Command::new("chattr")
            .arg("+i")
            .arg(dir)
            .stderr(Stdio::null())
            .status();
        (!writable()).then_some(me)
    }
}

impl Drop for ReadOnly {
    fn drop(&mut self) {
        use std::os::unix::fs::PermissionsExt;
        let _ = std::process::Command::new("chattr")
            .arg("-i")
            .arg(&self.0)
            .stderr(Stdio::null())
            .status();
        let _ = std::fs::set_permissions(&self.0, std::fs::Permissions::from_mode(0o755));
    }
}

#[test]
fn an_unwritable_destination_is_refused_without_writing_anything() {
    let tmp = tempfile::tempdir().unwrap();
    let file = scenario_with_duration(tmp.path(), "c_grade", Some(2.0));
    let regular = tmp.path().join("plain.txt");
    std::fs::write(&regular, "not a folder").unwrap();
    let ro = tmp.path().join("ro");
    std::fs::create_dir(&ro).unwrap();
    let guard = ReadOnly::new(&ro);
    if guard.is_none() {
        eprintln!(
            "note: cannot make a read-only folder here (no chattr): the read-only cases are skipped"
        );
    }

    let mut outs = vec![
        (regular.join("out"), regular.clone()),
        (regular.clone(), regular.clone()),
    ];
    if guard.is_some() {
        outs.push((ro.join("out"), ro.clone()));
        outs.push((ro.clone(), ro.clone()));
    }
    let before = snapshot(tmp.path());
    for (out, named) in outs {
        let o = suspviz()
            .arg("run")
            .arg(&file)
            .arg("--out")
            .arg(&out)
            .arg("-q")
            .output()
            .unwrap();
        let err = text(&o.stderr);
        let what = format!(
            "--out {}: status {:?}, stderr {err:?}",
            out.display(),
            o.status
        );
        assert!(!o.status.success() && o.status.code().is_some(), "{what}");
        assert!(!err.contains("panicked"), "{what}");
        let lines: Vec<&str> = err.lines().collect();
        assert!(
            lines.len() == 1 && lines[0].starts_with("error: "),
            "expected one error line: {what}"
        );
        assert!(
            err.contains(&named.display().to_string()),
            "the path is not named: {what}"
        );
        assert_eq!(
            snapshot(tmp.path()),
            before,
            "something was written: {what}"
        );
        assert!(names_in(&ro).is_empty(), "{what}");
    }
    drop(guard);
}

/// The pid of a process that has ended (and was reaped): a killed run's.
fn dead_pid() -> u32 {
    let mut child = std::process::Command::new("true").spawn().unwrap();
    let pid = child.id();
    child.wait().unwrap();
    pid
}

#[test]
fn what_killed_runs_left_is_put_right_before_the_next_run_looks() {
    let tmp = tempfile::tempdir().unwrap();
    let file = scenario_with_duration(tmp.path(), "c_grade", Some(2.0));
    let reference = tmp.path().join("reference");
    run_ok(&file, &reference, &[]);
    // A run killed between moving the previous recording aside and moving its own in (where
    // the folders cannot be exchanged in one step), and another killed mid-run.
    let out = tmp.path().join("out");
    let aside = out.join(format!(".c_grade.old-{}", dead_pid()));
    copy_dir(&reference.join("c_grade"), &aside);
    std::fs::write(aside.join("MARKER"), "previous recording").unwrap();
    let previous = snapshot(&aside);
    let partial = out.join(format!(".c_grade.tmp-{}", dead_pid()));
    std::fs::create_dir_all(&partial).unwrap();
    std::fs::write(partial.join("indexes.parquet"), "half a table").unwrap();

    // The previous recording is back in place, so a run without --force is refused.
    let o = suspviz()
        .arg("run")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .arg("-q")
        .output()
        .unwrap();
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--force"), "{err}");
    let dest = out.join("c_grade");
    assert_eq!(
        snapshot(&dest),
        previous,
        "the previous recording is not back"
    );
    assert_eq!(names_in(&out), ["c_grade"], "leftovers");
}

// ---------------------------------------------------------------------------------------
// 3. Determinism

#[test]
fn outputs_are_byte_identical_across_jobs_and_runs() {
    let tmp = tempfile::tempdir().unwrap();
    for (name, duration) in [("c_grade", Some(20.0)), ("random_pulse", None)] {
        let file = scenario_with_duration(tmp.path(), name, duration);
        let mut runs = Vec::new();
        for (i, jobs) in ["1", "2", "2"].iter().enumerate() {
            let out = tmp.path().join(format!("{name}-{i}-jobs{jobs}"));
            run_ok(&file, &out, &["--jobs", jobs]);
            runs.push((format!("--jobs {jobs} (run {})", i + 1), out.join(name)));
        }
        for table in ["indexes.parquet", "frequency.parquet", "timeseries.parquet"] {
            let first = std::fs::read(runs[0].1.join(table))
                .unwrap_or_else(|e| panic!("{name}: {table}: {e}"));
            assert!(
                first.len() > 1000,
                "{name}: {table} is only {} bytes",
                first.len()
            );
            for (label, dir) in &runs[1..] {
                let other = std::fs::read(dir.join(table)).unwrap();
                assert!(
                    other == first,
                    "{name}: {table} of {label} differs from {} ({} vs {} bytes)",
                    runs[0].0,
                    other.len(),
                    first.len()
                );
            }
        }
    }
}

/// The two-axle truck's sweeps pack consecutive roads' runs into shared batches, in tasks
/// of whole batches that depend on the threads: eight batches on one thread, four on two,
/// one on eight (where nearly every road is cut between two tasks and generated in each).
/// Every table and the report must be the same bytes on all three.
#[test]
fn two_axle_outputs_are_byte_identical_across_jobs() {
    let tmp = tempfile::tempdir().unwrap();
    let t = std::fs::read_to_string(repo().join("scenarios/truck_two_axle.toml")).unwrap();
    let short = t.replace("duration_s = 30.0", "duration_s = 3.0");
    assert_eq!(
        short.matches("duration_s = 3.0").count(),
        4,
        "the truck's four road segments are shortened"
    );
    let file = common::write(tmp.path(), "truck_two_axle.toml", &short);
    let runs: Vec<(String, PathBuf)> = ["1", "2", "8"]
        .iter()
        .map(|jobs| {
            let out = tmp.path().join(format!("jobs{jobs}"));
            run_ok(&file, &out, &["--jobs", jobs, "--timeseries", "none"]);
            (format!("--jobs {jobs}"), out.join("truck_two_axle"))
        })
        .collect();
    for file in ["indexes.parquet", "frequency.parquet", "report.json"] {
        let first = std::fs::read(runs[0].1.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert!(first.len() > 1000, "{file} is only {} bytes", first.len());
        for (label, dir) in &runs[1..] {
            let other = std::fs::read(dir.join(file)).unwrap();
            assert!(
                other == first,
                "{file} of {label} differs from {} ({} vs {} bytes)",
                runs[0].0,
                other.len(),
                first.len()
            );
        }
    }
}

// ---------------------------------------------------------------------------------------
// 4. No overwrite without --force

#[test]
fn a_second_run_without_force_is_refused_and_changes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let file = scenario_with_duration(tmp.path(), "c_grade", Some(10.0));
    let out = tmp.path().join("out");
    run_ok(&file, &out, &[]);
    let dest = out.join("c_grade");
    let first = snapshot(&dest);
    assert!(first.contains_key("indexes.parquet"), "{first:?}");
    std::thread::sleep(Duration::from_millis(20)); // a rewrite would show in the times
    let o = suspviz()
        .arg("run")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .arg("-q")
        .output()
        .unwrap();
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    let lines: Vec<&str> = err.lines().collect();
    assert!(
        lines.len() == 1 && lines[0].starts_with("error: "),
        "{err:?}"
    );
    assert!(
        err.contains("--force") && err.contains(&dest.display().to_string()),
        "{err}"
    );
    assert_eq!(snapshot(&dest), first, "the first recording was touched");
    assert_eq!(names_in(&out), ["c_grade"], "leftovers");
    // And --force does replace it.
    std::fs::write(dest.join("MARKER"), "old").unwrap();
    run_ok(&file, &out, &["--force"]);
    assert_eq!(
        contents(&snapshot(&dest)),
        contents(&first),
        "--force gave a different recording"
    );
    assert_eq!(names_in(&out), ["c_grade"], "leftovers after --force");
}

/// Runs suspviz with `args` (`MNT` in them is a tmpfs of `size`): its exit code and stderr
/// (the mount point written `MNT`), and what the tmpfs holds afterwards; `None` where no
/// tmpfs can be mounted. A run that has not ended after two minutes is killed and fails the
/// test (a failed write once hung the run).
fn run_into_small_tmpfs(size: &str, args: &[&str]) -> Option<(Option<i32>, String, Vec<String>)> {
    let tmp = tempfile::tempdir().unwrap();
    let mnt = tmp.path().join("small");
    std::fs::create_dir(&mnt).unwrap();
    let m = mnt.to_str().unwrap();
    let mounted = std::process::Command::new("mount")
        .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs", m])
        .output()
        .is_ok_and(|o| o.status.success());
    if !mounted {
        return None;
    }
    let args: Vec<String> = args.iter().map(|a| a.replace("MNT", m)).collect();
    let o = suspviz()
        .current_dir(repo())
        .args(&args)
        .timeout(Duration::from_secs(120))
        .output()
        .unwrap();
    let names = names_in(&mnt);
    let _ = std::process::Command::new("umount").arg(&mnt).status();
    let err = text(&o.stderr);
    // A signal ended it: assert_cmd killed it at the timeout.
    assert!(
        o.status.signal().is_none(),
        "{args:?} into a full {size} tmpfs did not end in two minutes: {err}"
    );
    Some((o.status.code(), err.replace(m, "MNT"), names))
}

/// A destination that fills up mid-run: the error names the file, nothing is left behind.
/// Needs a small tmpfs (root can mount one here and in CI); says so loudly otherwise. With
/// the default outputs the time series fill it; with `--timeseries none`, a tmpfs that holds
/// the tables but not `sweeps.rrd` makes the Rerun writer fail first; the two-axle vehicle
/// writes its tables through the same writer as the quarter car; `road --out` removes the
/// folder it made.
#[test]
fn a_full_destination_names_the_file_and_keeps_nothing() {
    let run = |scenario: &'static str| ["run", scenario, "--out", "MNT", "--quiet"];
    let c_grade = run("scenarios/c_grade.toml");
    let bare = [&c_grade[..], &["--timeseries", "none"]].concat();
    let two_axle = run("scenarios/truck_two_axle.toml");
    let road = ["road", "scenarios/roads/pave.crg", "--out", "MNT/road"];
    for (size, args, file) in [
        ("2M", &c_grade[..], ""),
        ("512k", &bare[..], "sweeps.rrd"),
        ("3M", &two_axle[..], ""),
        ("200k", &road[..], ""),
    ] {
        let Some((code, err, names)) = run_into_small_tmpfs(size, args) else {
            eprintln!(
                "NOTE: NOT RUN: cannot mount a small tmpfs here; the full-destination case was not checked"
            );
            return;
        };
        let case = format!("{args:?} into {size}");
        assert_eq!(code, Some(1), "{case}: {err}");
        let names_a_file = [".rrd: ", ".parquet: "].iter().any(|e| err.contains(e));
        assert!(
            err.contains("MNT/") && names_a_file && err.contains(file),
            "{case}: the error names no file: {err}"
        );
        assert!(err.contains("No space left"), "{case}: {err}");
        // Said once: a cause that only repeats the message before it is left out.
        assert_eq!(err.matches("No space left").count(), 1, "{case}: {err}");
        assert!(!err.contains("panicked"), "{case}: {err}");
        assert!(names.is_empty(), "{case}: left behind: {names:?}");
    }
}
