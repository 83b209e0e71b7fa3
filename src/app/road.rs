//! `suspviz road`: what a road is (ISO 8608 class, IRI, RMS road velocity), for a profile
//! file or the road a scenario drives; printed, and written as files with `--out`. The
//! describing is the road's own work ([`crate::road::describe`]); this is the command.

use std::path::{Path, PathBuf};

use anyhow::Context;

use crate::error::{Num, UsageError};
use crate::road::describe::{self, Drive};
use crate::road::profile;
use crate::road::roughness::Described;
use crate::scenario::AnyScenario;
use crate::scenario::validate::numbers::MAX_SPEED_KMH;

/// What `road` is asked to do.
#[derive(Debug, Clone)]
pub struct RoadArgs {
    /// A profile file (.csv, .parquet, .crg) or a scenario (.toml).
    pub file: PathBuf,
    /// .crg: the long section at this lateral offset, m.
    pub lateral_m: Option<f64>,
    /// The speed a generated road is sampled at (default the scenario's first); for a
    /// profile file, the speed of the RMS road velocity.
    pub speed_kmh: Option<f64>,
    pub json: bool,
    /// Write `road.parquet`, `road_psd.parquet` and `road.rrd` into this folder.
    pub out: Option<PathBuf>,
}

fn usage(message: String) -> anyhow::Error {
    UsageError(message).into()
}

/// The road a scenario drives, or a profile file, described (see [`crate::road::roughness`]).
pub fn describe_road(args: &RoadArgs) -> anyhow::Result<Described> {
    if let Some(v) = args.speed_kmh
        && !(v.is_finite() && v > 0.0 && v <= MAX_SPEED_KMH)
    {
        return Err(usage(format!(
            "--speed-kmh {} is not allowed: must be > 0 and at most {MAX_SPEED_KMH} km/h",
            Num(v)
        )));
    }
    if let Some(l) = args.lateral_m
        && !l.is_finite()
    {
        return Err(usage(format!("--lateral-m {l} is not a finite number")));
    }
    let is_scenario = args
        .file
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("toml"));
    if !is_scenario {
        let given = args.file.display().to_string();
        let read = profile::read(
            &args.file,
            &given,
            &crate::road::file::Columns::default(),
            args.lateral_m.unwrap_or(0.0),
        );
        let p = read.map_err(|e| usage(e.to_string()))?;
        return Ok(describe::profile_file(p, given, args.speed_kmh));
    }
    if args.lateral_m.is_some() {
        return Err(usage(format!(
            "--lateral-m is for a .crg file; {} sets road.lateral_m itself",
            args.file.display()
        )));
    }
    let scenario = crate::scenario::load_any(&args.file).map_err(|e| usage(e.to_string()))?;
    // The road is the scenario's whatever its layout: a two-axle vehicle's rear wheel meets
    // the same profile, the wheelbase's travel time later.
    macro_rules! drive_of {
        ($s:expr) => {
            (
                &$s.name,
                &$s.road,
                $s.road_summary.as_ref(),
                &$s.speeds_kmh,
                &$s.durations_s,
                $s.sim,
                &$s.seeds,
            )
        };
    }
    let ((name, road, summary, speeds, durations, sim, seeds), two_axle) = match &scenario {
        AnyScenario::Quarter(s) => (drive_of!(s), None),
        AnyScenario::TwoAxle(s) => (drive_of!(s), Some(&s.vehicle)),
    };
    let laps = crate::scenario::road_laps(road, speeds, durations);
    let drive = Drive {
        scenario_name: name,
        road,
        summary,
        speeds_kmh: speeds,
        durations_s: durations,
        duration_s: sim.duration_s,
        dt_s: sim.dt_s,
        seed: seeds[0],
        laps: &laps,
    };
    let mut described = describe::driven(&drive, args.speed_kmh);
    if let Some(vehicle) = two_axle {
        let at = |v: f64| {
            let delay = vehicle.delay_s(crate::units::Speed::from_kmh(v).m_s());
            format!("{delay:.3} s at {} km/h", Num(v))
        };
        let delays: Vec<String> = match args.speed_kmh {
            Some(v) => vec![at(v)],
            None => speeds.iter().map(|&v| at(v)).collect(),
        };
        described.notes.push(format!(
            "a two-axle vehicle: both axles drive this road, the rear wheel the wheelbase ({} m) later: {}",
            Num(vehicle.wheelbase_m),
            delays.join(", ")
        ));
    }
    Ok(described)
}

/// `suspviz road`.
pub fn road(args: &RoadArgs) -> anyhow::Result<()> {
    let described = describe_road(args)?;
    if let Some(out) = &args.out {
        write_files(out, &described)?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&described.json())?);
    } else {
        print!("{}", described.text());
    }
    Ok(())
}

/// `road.parquet`, `road_psd.parquet` and `road.rrd` into `out`, each whole or not at all
/// (written into a temporary folder inside it, then moved). A folder made for them goes
/// again when they cannot be written.
fn write_files(out: &Path, described: &Described) -> anyhow::Result<()> {
    let made = !out.exists();
    std::fs::create_dir_all(out)
        .with_context(|| format!("cannot create the output folder {}", out.display()))?;
    let tmp = out.join(format!(".road.tmp-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
    let written = crate::output::parquet::write_road(&tmp, described)
        .and_then(|()| crate::output::rerun::write_road(&tmp.join("road.rrd"), described))
        .and_then(|()| {
            for f in ["road.parquet", "road_psd.parquet", "road.rrd"] {
                std::fs::rename(tmp.join(f), out.join(f))
                    .with_context(|| format!("cannot move {f} into {}", out.display()))?;
            }
            Ok(())
        });
    let _ = std::fs::remove_dir_all(&tmp);
    if written.is_err() && made {
        // Only while empty: nothing else is ever removed.
        let _ = std::fs::remove_dir(out);
    }
    written.with_context(|| format!("cannot write the road files into {}", out.display()))
}
