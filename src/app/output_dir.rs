//! The atomic output folder: a command that writes a recording writes it into a temporary
//! folder beside its destination and moves it into place only when everything is written, so
//! a reader sees the previous recording or the new one, never half of one.
//!
//! [`Guard::install`] comes first: from then on SIGINT and SIGTERM are handled by a thread
//! that removes the temporary folder (if any) and exits 130 / 143. [`Guard::start`] tidies up
//! after killed runs and creates the temporary folder; [`Guard::finish`] commits it or, when
//! the work failed, removes it.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use anyhow::Context;

/// What the signal handler must undo.
#[derive(Debug, Clone, PartialEq)]
enum Phase {
    /// Nothing written yet: a signal just exits.
    Preparing,
    /// Results go into this temporary folder: a signal removes it, then exits.
    Writing(PathBuf),
    /// Results are in place: a signal is left to end the process normally.
    Done,
}

/// The signal guard of one writing command.
pub(super) struct Guard {
    phase: Arc<Mutex<Phase>>,
}

/// A temporary folder being written, and where it goes.
pub(super) struct Staging {
    /// The temporary folder (`.NAME.tmp-PID` beside the destination).
    pub tmp: PathBuf,
    /// The destination `NAME`.
    pub dest: PathBuf,
}

impl Guard {
    /// Installs the SIGINT/SIGTERM handler. First thing: from here on a signal leaves
    /// nothing behind.
    pub fn install() -> anyhow::Result<Self> {
        let phase = Arc::new(Mutex::new(Phase::Preparing));
        install_signal_handler(phase.clone())?;
        Ok(Self { phase })
    }

    /// Creates the folder `dest` goes into (if missing), tidies up after killed runs of the
    /// same destination, and creates the temporary folder under the signal guard.
    pub fn start(&self, dest: &Path) -> anyhow::Result<Staging> {
        let parent = match dest.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
            _ => PathBuf::from("."),
        };
        let name = dest
            .file_name()
            .with_context(|| format!("{}: not a folder name", dest.display()))?
            .to_string_lossy()
            .into_owned();
        std::fs::create_dir_all(&parent)
            .with_context(|| format!("cannot create the output folder {}", parent.display()))?;
        clean_stale(&parent, &name);
        let tmp = parent.join(format!(".{name}.tmp-{}", std::process::id()));
        let mut p = self.phase.lock().expect("signal guard");
        std::fs::create_dir(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
        *p = Phase::Writing(tmp.clone());
        Ok(Staging {
            tmp,
            dest: dest.to_owned(),
        })
    }

    /// Moves the temporary folder into place (keeping the entry `keep` of the old
    /// destination, if any), or removes it when `result` failed; either way the signal guard
    /// is done.
    pub fn finish<T>(
        &self,
        staging: &Staging,
        keep: Option<&str>,
        result: anyhow::Result<T>,
    ) -> anyhow::Result<T> {
        let _p = self.phase.lock().map(|mut p| {
            *p = Phase::Done;
            p
        });
        let value = match result {
            Ok(v) => v,
            Err(e) => {
                let _ = std::fs::remove_dir_all(&staging.tmp);
                return Err(e);
            }
        };
        if let Err(e) = commit(&staging.tmp, &staging.dest, keep) {
            let _ = std::fs::remove_dir_all(&staging.tmp);
            return Err(e);
        }
        Ok(value)
    }
}

/// Moves the finished temporary folder into place; an existing recording (with `--force`,
/// or the one `merge` completes) is moved aside first and removed only once the new one is
/// in place, after its entry `keep` (the shards of a merge) is moved into the new one.
fn commit(tmp: &Path, dest: &Path, keep: Option<&str>) -> anyhow::Result<()> {
    let old = dest.with_file_name(format!(
        ".{}.old-{}",
        dest.file_name().unwrap_or_default().to_string_lossy(),
        std::process::id()
    ));
    let had_old = dest.exists();
    if had_old {
        std::fs::rename(dest, &old)
            .with_context(|| format!("cannot move the old {} aside", dest.display()))?;
    }
    if let Err(e) = std::fs::rename(tmp, dest) {
        if had_old {
            let _ = std::fs::rename(&old, dest);
        }
        return Err(e).with_context(|| format!("cannot move the results into {}", dest.display()));
    }
    if had_old {
        if let Some(k) = keep.filter(|k| old.join(k).exists()) {
            std::fs::rename(old.join(k), dest.join(k)).with_context(|| {
                format!(
                    "cannot move {} into {}",
                    old.join(k).display(),
                    dest.display()
                )
            })?;
        }
        let _ = std::fs::remove_dir_all(&old);
    }
    Ok(())
}

/// Tidies up after killed runs of this destination (their process is gone): removes their
/// temporary folders, and puts back a previous recording that a run killed mid-commit had
/// moved aside (when the destination is missing), so no complete recording is ever lost.
fn clean_stale(out: &Path, name: &str) {
    let Ok(entries) = std::fs::read_dir(out) else {
        return;
    };
    let dead = |file: &str, prefix: &str| {
        file.strip_prefix(prefix)
            .and_then(|p| p.parse::<u32>().ok())
            .is_some_and(|pid| {
                pid != std::process::id() && !Path::new(&format!("/proc/{pid}")).exists()
            })
    };
    let dest = out.join(name);
    for e in entries.flatten() {
        let file = e.file_name().to_string_lossy().to_string();
        if dead(&file, &format!(".{name}.tmp-")) {
            let _ = std::fs::remove_dir_all(e.path());
        } else if dead(&file, &format!(".{name}.old-")) {
            if dest.exists() {
                let _ = std::fs::remove_dir_all(e.path());
            } else {
                let _ = std::fs::rename(e.path(), &dest);
            }
        }
    }
}

fn install_signal_handler(phase: Arc<Mutex<Phase>>) -> anyhow::Result<()> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM])?;
    std::thread::spawn(move || {
        for sig in signals.forever() {
            // Holding the lock: the main thread is not in the middle of moving results.
            let p = phase.lock().unwrap_or_else(|p| p.into_inner());
            match &*p {
                Phase::Done => continue, // results are in place: finish normally
                Phase::Writing(tmp) => {
                    let _ = std::fs::remove_dir_all(tmp);
                }
                Phase::Preparing => {}
            }
            eprintln!(
                "suspviz: interrupted: nothing was written (the previous recording, if any, is untouched)"
            );
            std::process::exit(128 + sig);
        }
    });
    Ok(())
}
