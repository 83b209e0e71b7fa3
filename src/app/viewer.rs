//! The Rerun viewer: found on PATH, started for `run --spawn` (streaming to it as the run
//! goes) and for `replay` (opening a recording's `.rrd` files).

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

use crate::error::UsageError;

/// The `rerun` executable on PATH.
fn find_rerun() -> Option<PathBuf> {
    std::env::var_os("PATH")?
        .to_str()?
        .split(':')
        .map(|d| Path::new(d).join("rerun"))
        .find(|p| p.is_file())
}

/// Starts a Rerun viewer for `run --spawn` and returns its address; without a viewer on
/// PATH the run goes on writing files only, and says how to get one.
pub(super) fn start() -> Option<crate::output::rerun::ViewerUri> {
    let Some(exe) = find_rerun() else {
        eprintln!(
            "warning: no `rerun` viewer on PATH, writing the files only: install it with `pip install rerun-sdk==0.36.3`"
        );
        return None;
    };
    let opts = rerun::SpawnOptions {
        executable_path: Some(exe.to_string_lossy().into_owned()),
        ..Default::default()
    };
    match rerun::spawn(&opts) {
        Ok(info) => format!("rerun+http://127.0.0.1:{}/proxy", info.port)
            .parse()
            .ok(),
        Err(e) => {
            eprintln!("warning: cannot start the rerun viewer ({e}), writing the files only");
            None
        }
    }
}

/// Opens a recording folder's `.rrd` files (or one `.rrd` file) in a Rerun viewer.
pub(super) fn open(path: &Path) -> anyhow::Result<()> {
    let files = rrd_files(path)?;
    let Some(rerun) = find_rerun() else {
        bail!(
            "no `rerun` viewer on PATH: install it with `pip install rerun-sdk==0.36.3`, then run `rerun {}`",
            path.display()
        );
    };
    std::process::Command::new(rerun)
        .args(&files)
        .spawn()
        .context("cannot start the rerun viewer")?;
    Ok(())
}

fn rrd_files(path: &Path) -> anyhow::Result<Vec<PathBuf>> {
    if path.is_file() {
        // A recording, not any file: the viewer would open a scenario or a table as nothing.
        if path.extension().is_none_or(|e| e != "rrd") {
            return Err(UsageError(format!(
                "{}: not a recording: give a .rrd file or a folder written by `suspviz run`",
                path.display()
            ))
            .into());
        }
        return Ok(vec![path.to_owned()]);
    }
    let mut files: Vec<PathBuf> = std::fs::read_dir(path)
        .map_err(|e| {
            UsageError(format!(
                "{}: cannot read ({e}); give a .rrd file or a folder written by `suspviz run`",
                path.display()
            ))
        })?
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "rrd"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(UsageError(format!(
            "{}: no .rrd files here (is it a folder written by `suspviz run`?)",
            path.display()
        ))
        .into());
    }
    Ok(files)
}
