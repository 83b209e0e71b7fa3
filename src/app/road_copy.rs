//! A profile road's file kept with its recording. `run` and `merge` copy the file the
//! scenario read into the recording's temporary folder (so the copy lands with the tables or
//! not at all), checked against the SHA-256 the tables record (`suspviz.road.sha256`);
//! `replay --verify` re-simulates from that copy, checked again, so a recording verifies
//! wherever it is moved, the original file gone.

use std::path::{Path, PathBuf};

use anyhow::Context;

use crate::error::UsageError;
use crate::road::file::{self as profile, Source};
use crate::road::roughness::Summary;

/// The copy's name in a recording folder: `road_profile.` and the extension of the file the
/// run read (which says how it is read: `csv`, `parquet`, `crg`).
pub(super) fn name(source: &Source) -> String {
    let ext = source
        .path
        .extension()
        .or_else(|| Path::new(&source.file).extension())
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    format!("road_profile.{ext}")
}

/// On a profile road, copies the file the scenario read into `dir`; refuses when the file
/// has changed since it was read (the copy would not be the road the run drives).
pub(super) fn keep(road: Option<&Summary>, dir: &Path) -> anyhow::Result<()> {
    let Some(source) = road.and_then(|r| r.source.as_ref()) else {
        return Ok(());
    };
    let copy = dir.join(name(source));
    std::fs::copy(&source.path, &copy).with_context(|| {
        format!(
            "cannot copy the road file {} into {}",
            source.path.display(),
            dir.display()
        )
    })?;
    let found =
        profile::sha256_file(&copy).with_context(|| format!("cannot read {}", copy.display()))?;
    if found != source.sha256 {
        return Err(UsageError(format!(
            "the road file {} ({}) changed while the run read it: its SHA-256 was {}, it is now {}; run the scenario again",
            source.file,
            source.path.display(),
            source.sha256,
            found
        ))
        .into());
    }
    Ok(())
}

/// The road file a recording `dir` was run on, for its re-simulation: the copy it keeps,
/// whose SHA-256 must be the recorded one; in a recording written before copies were kept,
/// the file at the path the run read, checked the same way.
pub(super) fn find(dir: &Path, source: &Source) -> Result<PathBuf, UsageError> {
    let copy = dir.join(name(source));
    if copy.exists() {
        let found = profile::sha256_file(&copy).map_err(|e| {
            UsageError(format!(
                "{}: the road file {} kept in the recording cannot be read: {e}",
                dir.display(),
                copy.display()
            ))
        })?;
        let what = "the recording's copy of the road file";
        return check(dir, source, what, &copy, &found).map(|()| copy);
    }
    let found = profile::sha256_file(&source.path).map_err(|e| {
        UsageError(format!(
            "{}: the recording keeps no copy of its road file {} ({} is missing), and the file the run read ({}) cannot be read: {e}",
            dir.display(),
            source.file,
            copy.display(),
            source.path.display()
        ))
    })?;
    check(dir, source, "the road file", &source.path, &found).map(|()| source.path.clone())
}

/// Refuses a road file `path` (`what`: which one) whose SHA-256 `found` is not the recorded
/// one.
fn check(
    dir: &Path,
    source: &Source,
    what: &str,
    path: &Path,
    found: &str,
) -> Result<(), UsageError> {
    if found == source.sha256 {
        return Ok(());
    }
    Err(UsageError(format!(
        "{}: {what} {} ({}) has changed since the run: its SHA-256 was {}, it is now {}; re-run the scenario",
        dir.display(),
        source.file,
        path.display(),
        source.sha256,
        found
    )))
}
