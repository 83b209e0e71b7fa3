//! `suspviz report DIR [-o FILE]`: a recording folder's report, to stdout or to a file.

use std::path::Path;

use anyhow::Context;

use crate::error::UsageError;

/// The report of a recording folder, from its tables alone: the layout, the scenario and
/// every value as `indexes.parquet` stores them (the folder's `scenario.toml` is not read).
pub fn of_folder(dir: &Path, format: crate::report::Format) -> anyhow::Result<String> {
    crate::output::shard::refuse_shard_folder(dir)?;
    let stored = crate::output::stored::load(dir)?;
    if crate::scenario::declares_two_axle(&stored.scenario_text) {
        return two_axle(dir, &stored, format);
    }
    let (scenario, outcome) = crate::output::stored::read_stored(dir, &stored)?;
    let spectra = crate::output::stored::spectra(dir)?;
    crate::report::render_with(&scenario, &outcome, &spectra, format)
}

/// A two-axle recording's report, rebuilt from its `indexes.parquet` as the quarter car's is:
/// the rows read as `run` wrote them (every column, of its type, finite), its stored scenario
/// validated again, each sweep's (or the map's, or the design's) cells from its rows, decided
/// by the method's own functions and rendered as `run` renders it.
fn two_axle(
    dir: &Path,
    stored: &crate::output::stored::Stored,
    format: crate::report::Format,
) -> anyhow::Result<String> {
    let files = super::replay::road_files(dir, stored)?;
    let scenario = super::replay::stored_two_axle(dir, stored, &files)?;
    let rebuilt = crate::output::stored::vehicle::rebuild(&stored.rows, &scenario)
        .map_err(|e| UsageError(format!("{}: {e}", dir.display())))?;
    let spectra = crate::output::stored::spectra(dir)?;
    super::vehicle::report_of(&scenario, &rebuilt, &spectra, format)
}

/// `suspviz report DIR [-o FILE]`: to stdout, or written whole to FILE (through a temporary
/// file beside it, so a reader never sees half a report and a failed write leaves nothing).
pub fn report(
    dir: &Path,
    format: crate::report::Format,
    output: Option<&Path>,
) -> anyhow::Result<()> {
    let text = of_folder(dir, format)?;
    let Some(path) = output else {
        print!("{text}");
        return Ok(());
    };
    // A device, a pipe or a descriptor's link (`/dev/stdout`, `/dev/null`) is written into as
    // it is: a file put in its place would replace it.
    match std::fs::metadata(path) {
        Ok(meta) if meta.is_dir() => {
            return Err(UsageError(format!(
                "-o {}: a folder, not a file; give a file name",
                path.display()
            ))
            .into());
        }
        Ok(meta) if !meta.is_file() => {
            use std::io::Write;
            return std::fs::OpenOptions::new()
                .write(true)
                .open(path)
                .and_then(|mut f| f.write_all(text.as_bytes()))
                .with_context(|| format!("cannot write the report to {}", path.display()));
        }
        _ => {}
    }
    // Through a link to the file it names, so the link stays a link.
    let resolved = path
        .is_symlink()
        .then(|| std::fs::canonicalize(path).ok())
        .flatten();
    let path = resolved.as_deref().unwrap_or(path);
    // A report is text: never over a table or a recording (`-o DIR/indexes.parquet`).
    if path.is_file()
        && path
            .extension()
            .is_some_and(|e| e == "parquet" || e == "rrd")
    {
        return Err(UsageError(format!(
            "-o {}: the file is a table or a recording, not a report; give another file name",
            path.display()
        ))
        .into());
    }
    let name = path.file_name().with_context(|| {
        format!(
            "cannot write the report to {}: not a file name",
            path.display()
        )
    })?;
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty())
        && !parent.is_dir()
    {
        return Err(UsageError(format!(
            "-o {}: there is no folder {}",
            path.display(),
            parent.display()
        ))
        .into());
    }
    let tmp = path.with_file_name(format!(
        ".{}.tmp-{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = std::fs::write(&tmp, text).and_then(|()| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.with_context(|| format!("cannot write the report to {}", path.display()))
}
