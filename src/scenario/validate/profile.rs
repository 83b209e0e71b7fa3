//! `[road]` with `kind = "profile"` (docs/model.md §3.6): the file read (or its recorded
//! description), the contact length against its length, the duration at each speed.

use std::path::Path;
use std::sync::Arc;

use super::Invalid;
use super::numbers::{Num, finite, non_negative, positive};
use super::road::check_road_keys;
use crate::road::RoadKind;
use crate::road::file::{Columns, FileError, Setting};
use crate::road::profile::{self, Profile, ProfileRoad};
use crate::road::roughness::Summary;
use crate::scenario::RoadFiles;
use crate::scenario::raw::RawRoad;
use crate::units::Speed;

/// A profile road: the keys checked as for every kind, the file read, the durations per
/// speed (`duration_s`, else the profile's length at each speed).
pub fn profile_road(
    r: &RawRoad,
    speeds_kmh: &[f64],
    path: &Path,
    files: &RoadFiles,
) -> Result<(RoadKind, Vec<f64>, Option<Summary>), Invalid> {
    // The keys that do not apply are refused as for every other kind.
    check_road_keys(r)?;
    let file = r.file.as_deref().ok_or_else(|| {
        Invalid::new(
            "road.file",
            "missing: kind = \"profile\" needs road.file (a .csv, .parquet or .crg file)",
        )
    })?;
    let lateral = finite("road.lateral_m", r.lateral_m.unwrap_or(0.0))?;
    let contact = non_negative("road.contact_length_m", r.contact_length_m.unwrap_or(0.0))?;
    let columns = Columns {
        distance: r.distance_column.clone(),
        elevation: r.elevation_column.clone(),
    };
    let (prof, summary) = match files {
        RoadFiles::Recorded(summary) => recorded(summary)?,
        _ => {
            let at = match files {
                RoadFiles::At(p) => p.clone(),
                _ => path.parent().unwrap_or(Path::new(".")).join(file),
            };
            let p = profile::read(&at, file, &columns, lateral).map_err(file_invalid)?;
            let (summary, _, _) = Summary::of(
                Some(p.source.clone()),
                &p.z_m,
                p.dx_m,
                p.mean_m,
                p.grade,
                contact,
            );
            (p, summary)
        }
    };
    let length = prof.length_m();
    if contact > 0.0 && contact > 0.5 * length {
        return Err(Invalid::new(
            "road.contact_length_m",
            format!(
                "{} m is more than half the profile's length {length} m",
                Num(contact)
            ),
        ));
    }
    let durations = match r.duration_s {
        Some(d) => vec![positive("road.duration_s", d)?; speeds_kmh.len()],
        None => speeds_kmh
            .iter()
            .map(|v| length / Speed::from_kmh(*v).m_s())
            .collect(),
    };
    let road = RoadKind::Profile(Arc::new(ProfileRoad::new(Arc::new(prof), contact)));
    Ok((road, durations, Some(summary)))
}

/// The recorded description standing in for the file (`report`): its length, no samples.
fn recorded(summary: &Summary) -> Result<(Profile, Summary), Invalid> {
    let source = summary
        .source
        .clone()
        .ok_or_else(|| Invalid::new("road.file", "the recording describes no road file"))?;
    let p = Profile {
        source,
        dx_m: summary.length_m,
        z_m: vec![0.0, 0.0],
        start_m: 0.0,
        mean_m: 0.0,
        grade: 0.0,
    };
    Ok((p, summary.clone()))
}

/// A profile file's error, at the `[road]` key it concerns.
fn file_invalid(e: FileError) -> Invalid {
    let key = match e.setting() {
        Setting::File => "road.file",
        Setting::LateralM => "road.lateral_m",
        Setting::DistanceColumn => "road.distance_column",
        Setting::ElevationColumn => "road.elevation_column",
    };
    Invalid::new(key, e.to_string())
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use crate::scenario::{ScenarioError, parse};

    /// A design on the profile road of `road` (the lines after `kind = "profile"`), the
    /// scenario file in `dir`.
    fn refused(dir: &Path, road: &str) -> ScenarioError {
        let text = format!(
            "name = \"p\"\n\
             [vehicle]\nsprung_mass_empty_kg = 1500.0\nsprung_mass_full_kg = 4200.0\n\
             unsprung_mass_kg = 450.0\ntire_stiffness_n_per_mm = 1800.0\n\
             tire_damping_ns_per_mm = 2.0\n\
             [limits]\ntravel_mm = 150.0\n\
             [run]\nspeeds_kmh = [20.0]\n\
             [design]\nstiffness_n_per_mm = 500.0\ntension_damping_ns_per_mm = 45.0\n\
             compression_damping_ns_per_mm = 25.0\n\
             [road]\nkind = \"profile\"\n{road}\n"
        );
        parse(&dir.join("p.toml"), &text).expect_err("the road is refused")
    }

    const PROFILE: &str = "distance_m,elevation_mm\n0,1\n0.1,2\n0.2,1\n0.3,3\n";

    #[test]
    fn a_profile_error_points_at_the_setting_it_concerns() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        std::fs::write(d.join("p.csv"), PROFILE).unwrap();
        std::fs::write(d.join("z.csv"), PROFILE.replace("elevation_mm", "z")).unwrap();
        std::fs::write(
            d.join("s.csv"),
            "distance_m,km_m,elevation_mm\n0,5,1\n0.1,4,2\n0.2,3,1\n0.3,2,3\n",
        )
        .unwrap();
        let cases = [
            (
                "file = \"p.csv\"\nlateral_m = 0.5",
                "road.lateral_m",
                "applies to OpenCRG",
            ),
            (
                "file = \"p.csv\"\ndistance_column = \"station\"",
                "road.distance_column",
                "no column \"station\"",
            ),
            (
                "file = \"p.csv\"\nelevation_column = \"height_mm\"",
                "road.elevation_column",
                "no column \"height_mm\"",
            ),
            (
                "file = \"z.csv\"",
                "road.elevation_column",
                "no column \"elevation_mm\"",
            ),
            (
                "file = \"z.csv\"\nelevation_column = \"z\"",
                "road.elevation_column",
                "has no unit",
            ),
            (
                "file = \"missing.csv\"",
                "road.file",
                "cannot read the road file",
            ),
            (
                "file = \"s.csv\"\ndistance_column = \"km_m\"",
                "road.distance_column",
                "line 3: distance 4 m after 5 m: distances must increase (the distances of column \"km_m\", as distance_column names it)",
            ),
        ];
        for (road, key, words) in cases {
            let e = refused(d, road);
            assert_eq!(e.key, key, "{road}: {e}");
            assert!(e.message.contains(words), "{road}: {e}");
            // The line of the key when the file sets it (the road's lines start at line 18).
            let setting = key.trim_start_matches("road.");
            if let Some(i) = road.lines().position(|l| l.starts_with(setting)) {
                assert_eq!(e.line, 18 + i, "{road}: {e}");
            }
        }
    }

    #[test]
    fn a_file_named_like_a_setting_is_still_the_file() {
        // The key comes from the error's kind, not from words in its message (the path).
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let name = "lateral_m_elevation_column.csv";
        std::fs::write(
            d.join(name),
            "distance_m,elevation_mm\n0,1\n0.1,2\n0.2,1\n0.15,3\n",
        )
        .unwrap();
        let e = refused(d, &format!("file = \"{name}\""));
        assert_eq!(e.key, "road.file", "{e}");
        assert!(
            e.message.contains("line 5") && e.message.contains("increase"),
            "{e}"
        );
    }
}
