//! The atomic output folder: a command that writes a recording writes it into a temporary
//! folder beside its destination and moves it into place only when everything is written, so
//! a reader sees the previous recording or the new one, never half of one.
//!
//! [`Guard::install`] comes first: from then on SIGINT and SIGTERM are handled by a thread
//! that removes the temporary folder (if any) and exits 130 / 143. [`tidy`] puts right what
//! killed runs left, [`Guard::start`] creates the temporary folder; [`Guard::finish`] commits it (one
//! atomic exchange with an existing destination) or, when the work failed, removes it.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use anyhow::Context;

/// What the signal handler must undo.
#[derive(Debug, Clone, PartialEq)]
enum Phase {
    /// Nothing written yet: a signal just exits.
    Preparing,
    /// Results go into this temporary folder: a signal removes it, and the folders made for
    /// it ([`Staging::created`]) where they are still empty, then exits.
    Writing(PathBuf, Vec<PathBuf>),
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
    dest: PathBuf,
    /// An entry of an existing destination that the new one takes over (a merge's shards).
    keep: Option<&'static str>,
    /// The folders that did not exist and were made to hold the destination, deepest first
    /// (a shard's `OUT/NAME/shards`, `OUT/NAME`): removed with the temporary folder where
    /// the run fails or is stopped and they are still empty, so that nothing is left behind.
    created: Vec<PathBuf>,
}

impl Guard {
    /// Installs the SIGINT/SIGTERM handler. First thing: from here on a signal leaves
    /// nothing behind.
    pub fn install() -> anyhow::Result<Self> {
        let phase = Arc::new(Mutex::new(Phase::Preparing));
        install_signal_handler(phase.clone())?;
        Ok(Self { phase })
    }

    /// Creates the folder `dest` goes into (if missing) and the temporary folder, under the
    /// signal guard. `keep`: an entry of an existing `dest` that the new one takes over. The
    /// caller has tidied up after killed runs first ([`tidy`]), before it looked at `dest`.
    pub fn start(&self, dest: &Path, keep: Option<&'static str>) -> anyhow::Result<Staging> {
        let (parent, name) = parent_and_name(dest)?;
        // The folders this run makes: those that are not found, nearest first, up to the
        // first that is. Through a `..` a missing name may stand for an existing folder, so
        // such a path records none.
        let created: Vec<PathBuf> = if parent
            .components()
            .any(|c| c == std::path::Component::ParentDir)
        {
            Vec::new()
        } else {
            parent
                .ancestors()
                .take_while(|a| {
                    !a.as_os_str().is_empty()
                        && matches!(std::fs::symlink_metadata(a), Err(e) if e.kind() == std::io::ErrorKind::NotFound)
                })
                .map(Path::to_owned)
                .collect()
        };
        let tmp = parent.join(format!(".{name}.tmp-{}", std::process::id()));
        let mut p = self.phase.lock().expect("signal guard");
        // Tried again: other shards of the same array that failed may remove the (empty)
        // folders between their creation and the temporary folder's.
        let not_found = |r: &std::io::Result<()>| matches!(r, Err(e) if e.kind() == std::io::ErrorKind::NotFound);
        let mut made = Ok(());
        for _ in 0..8 {
            let dirs = std::fs::create_dir_all(&parent);
            if not_found(&dirs) {
                continue;
            }
            dirs.with_context(|| format!("cannot create the output folder {}", parent.display()))?;
            made = std::fs::create_dir(&tmp);
            if !not_found(&made) {
                break;
            }
        }
        made.with_context(|| format!("cannot create {}", tmp.display()))?;
        *p = Phase::Writing(tmp.clone(), created.clone());
        Ok(Staging {
            tmp,
            dest: dest.to_owned(),
            keep,
            created,
        })
    }

    /// Moves the temporary folder into place, or removes it when `result` failed; either way
    /// the signal guard is done.
    pub fn finish<T>(&self, staging: &Staging, result: anyhow::Result<T>) -> anyhow::Result<T> {
        let _p = self.phase.lock().map(|mut p| {
            *p = Phase::Done;
            p
        });
        let value = match result {
            Ok(v) => v,
            Err(e) => {
                discard(&staging.tmp, &staging.created);
                return Err(e);
            }
        };
        if let Err(e) = commit(staging) {
            // What the commit took over from the old destination goes back first.
            rescue(&staging.tmp, &staging.dest, staging.keep);
            discard(&staging.tmp, &staging.created);
            return Err(e);
        }
        Ok(value)
    }
}

fn parent_and_name(dest: &Path) -> anyhow::Result<(PathBuf, String)> {
    let parent = match dest.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
        _ => PathBuf::from("."),
    };
    let name = dest
        .file_name()
        .with_context(|| format!("{}: not a folder name", dest.display()))?
        .to_string_lossy()
        .into_owned();
    Ok((parent, name))
}

/// Puts the finished temporary folder in place of the destination, in one step: there is
/// always a complete recording at the destination, the old one until the new one. An existing
/// destination (with `--force`, or the one `merge` completes) first hands its entry `keep` to
/// the new one; it is exchanged with the temporary folder, whose name it then leaves by, so a
/// process killed at any moment leaves at most its own `.NAME.tmp-PID` behind, which the next
/// run removes ([`tidy`]).
fn commit(staging: &Staging) -> anyhow::Result<()> {
    let Staging {
        tmp, dest, keep, ..
    } = staging;
    let moved = || format!("cannot move the results into {}", dest.display());
    if std::fs::symlink_metadata(dest).is_err() {
        return std::fs::rename(tmp, dest).with_context(moved);
    }
    if let Some(k) = keep.filter(|k| dest.join(k).exists()) {
        std::fs::rename(dest.join(k), tmp.join(k))
            .with_context(|| format!("cannot move {} aside", dest.join(k).display()))?;
    }
    if exchange(tmp, dest).with_context(moved)? {
        // The temporary folder's name now holds the old recording.
        remove(tmp);
        return Ok(());
    }
    // No exchange on this system or file system: the old recording is moved aside first (a
    // run killed between the two renames leaves it as `.NAME.old-PID`, which the next run
    // puts back), and removed once the new one is in place.
    let old = dest.with_file_name(format!(
        ".{}.old-{}",
        dest.file_name().unwrap_or_default().to_string_lossy(),
        std::process::id()
    ));
    std::fs::rename(dest, &old)
        .with_context(|| format!("cannot move the old {} aside", dest.display()))?;
    if let Err(e) = std::fs::rename(tmp, dest) {
        let _ = std::fs::rename(&old, dest);
        return Err(e).with_context(moved);
    }
    remove(&old);
    Ok(())
}

/// Exchanges the folders `a` and `b` atomically; `false` where the system or the file system
/// cannot (nothing was moved then).
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<bool> {
    use rustix::fs::{CWD, RenameFlags, renameat_with};
    use rustix::io::Errno;
    match renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE) {
        Ok(()) => Ok(true),
        Err(Errno::INVAL | Errno::NOSYS | Errno::OPNOTSUPP) => Ok(false),
        Err(e) => Err(e.into()),
    }
}

#[cfg(not(target_os = "linux"))]
fn exchange(_a: &Path, _b: &Path) -> std::io::Result<bool> {
    Ok(false)
}

/// Removes a folder (or a file that was replaced by one).
fn remove(path: &Path) {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.is_dir() => {
            let _ = std::fs::remove_dir_all(path);
        }
        Ok(_) => {
            let _ = std::fs::remove_file(path);
        }
        Err(_) => {}
    }
}

/// Moves the entry `keep` of the folder `from` back into `dest` when `dest` lacks it: what a
/// commit had taken over from the old destination (a merge's shards) is never lost.
fn rescue(from: &Path, dest: &Path, keep: Option<&str>) {
    let Some(k) = keep else {
        return;
    };
    if from.join(k).exists() && !dest.join(k).exists() {
        let _ = std::fs::create_dir_all(dest);
        let _ = std::fs::rename(from.join(k), dest.join(k));
    }
}

/// Tidies up after killed runs of the destination `dest` (their process is gone): puts back
/// a previous recording that a run killed mid-commit had moved aside (when the destination is
/// missing), moves its entry `keep` back into the destination when a killed commit had taken
/// it (a merge's shards), and removes their temporary folders. No complete recording, and
/// nothing kept, is ever lost.
pub(super) fn tidy(dest: &Path, keep: Option<&str>) {
    let Ok((parent, name)) = parent_and_name(dest) else {
        return;
    };
    let Ok(entries) = std::fs::read_dir(&parent) else {
        return;
    };
    let dead = |file: &str, prefix: &str| {
        file.strip_prefix(prefix)
            .and_then(|p| p.parse::<u32>().ok())
            .is_some_and(|pid| {
                pid != std::process::id() && !Path::new(&format!("/proc/{pid}")).exists()
            })
    };
    let (mut olds, mut tmps) = (Vec::new(), Vec::new());
    for e in entries.flatten() {
        let file = e.file_name().to_string_lossy().to_string();
        if dead(&file, &format!(".{name}.tmp-")) {
            tmps.push(e.path());
        } else if dead(&file, &format!(".{name}.old-")) {
            olds.push(e.path());
        }
    }
    for old in olds {
        if dest.exists() {
            remove(&old);
        } else {
            let _ = std::fs::rename(&old, dest);
        }
    }
    for tmp in tmps {
        rescue(&tmp, dest, keep);
        remove(&tmp);
    }
}

/// Removes the temporary folder of a run that failed or is being interrupted, then each
/// folder of `created` (deepest first) while it is empty: one that another process writes
/// into stays, and so do those above it.
///
/// The run's threads may still be creating files in the temporary folder (its tables at the
/// start, the scenario at the end): a file created while the folder is being emptied makes
/// the last step fail, so it is tried again until the folder is gone (once it is, no file
/// can be created in it).
fn discard(tmp: &Path, created: &[PathBuf]) {
    for _ in 0..100 {
        match std::fs::remove_dir_all(tmp) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => continue,
            _ => break,
        }
    }
    for d in created {
        if std::fs::remove_dir(d).is_err() {
            return;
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
                Phase::Writing(tmp, created) => discard(tmp, created),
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
