//! The writer of every `.rrd` file suspviz makes: Rerun's own encoder, with its footer (the
//! index the viewer and `rerun rrd` read for random access), on a thread of its own, with or
//! without LZ4.
//!
//! Rerun's `FileSink` is not used, for two reasons:
//! - **A failed write hung the run.** When a write fails (a full disk, a file-size limit), its
//!   writer thread logs the error and stops, and the next `flush_blocking` then waits for it
//!   forever. Here the writer keeps the first error and every later flush returns it, so the
//!   run ends with an error that names the file (and its temporary folder goes).
//! - **LZ4 is not always worth it.** `FileSink` always compresses every chunk, on its one
//!   writer thread. With the default outputs the time series' writer is the run's last thread,
//!   and LZ4 was 11 % of the run's CPU there, the largest single part of what the outputs add
//!   to the bare run. The time series are written as encoded: the default run takes 0.83 of
//!   the time, and `timeseries.rrd` is 1.9 times as large (the samples are noise-like doubles;
//!   docs/speed.md). The small files (sweeps, indexes, road) keep LZ4.
//!
//! The stream header names the encoding, and every reader of the format (the viewer,
//! `rerun rrd`, `rerun-sdk`) decodes either. [`RrdFile::close`] ends the file (its end marker
//! and footer) and returns the first error met, so a file that could not be completed is an
//! error, not a warning.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

use anyhow::Context;
use rerun::RecordingStream;
use rerun::external::re_log_encoding::{EncodingOptions, rrd::Encoder};
use rerun::external::re_log_types::LogMsg;
use rerun::sink::{LogSink, SinkFlushError};

/// How a file's chunks are stored.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Compression {
    /// LZ4 on every chunk, as Rerun's own writer does: the small files (sweeps, indexes, road).
    Lz4,
    /// As encoded: the time series, whose writer is the run's last thread and whose samples
    /// LZ4 only halves.
    None,
}

enum Command {
    Send(LogMsg),
    Flush(SyncSender<Result<(), String>>),
}

/// What the stream's sink and the file's owner share: the way to the writer thread.
struct Shared {
    tx: Mutex<Option<SyncSender<Command>>>,
    handle: Mutex<Option<std::thread::JoinHandle<Result<(), String>>>>,
    path: PathBuf,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

impl Shared {
    /// Ends the stream and waits for the file: the first error met while writing, if any.
    /// Once ended, later calls return `Ok`.
    fn end(&self) -> Result<(), String> {
        lock(&self.tx).take();
        match lock(&self.handle).take() {
            Some(h) => h
                .join()
                .unwrap_or_else(|_| Err("its writer panicked".into())),
            None => Ok(()),
        }
    }
}

impl Drop for Shared {
    /// A run that stops early still completes (or abandons) the file before its folder goes.
    fn drop(&mut self) {
        let _ = self.end();
    }
}

/// The file's end of the stream: kept by whoever opened it, to close it.
pub(super) struct RrdFile {
    shared: Arc<Shared>,
}

/// The stream's end: the sink a [`RecordingStream`] sends every message to.
struct RrdFileSink {
    shared: Arc<Shared>,
}

/// Creates `path` and the sink that writes it, started on a thread of its own.
pub(super) fn create(
    path: &Path,
    compression: Compression,
) -> anyhow::Result<(Box<dyn LogSink>, RrdFile)> {
    let cannot = || format!("cannot create {}", path.display());
    let file = std::fs::File::create(path).with_context(cannot)?;
    let options = match compression {
        Compression::Lz4 => EncodingOptions::PROTOBUF_COMPRESSED,
        Compression::None => EncodingOptions::PROTOBUF_UNCOMPRESSED,
    };
    let encoder = Encoder::new_eager(
        re_build_info::CrateVersion::LOCAL,
        options,
        std::io::BufWriter::with_capacity(1 << 20, file),
    )
    .with_context(cannot)?;
    let (tx, rx) = sync_channel(1024);
    let handle = std::thread::Builder::new()
        .name("suspviz-rrd-writer".into())
        .spawn(move || write_all(encoder, rx))
        .with_context(cannot)?;
    let shared = Arc::new(Shared {
        tx: Mutex::new(Some(tx)),
        handle: Mutex::new(Some(handle)),
        path: path.to_path_buf(),
    });
    let sink = RrdFileSink {
        shared: shared.clone(),
    };
    Ok((Box::new(sink), RrdFile { shared }))
}

impl RrdFile {
    /// Waits until everything `rec` was given is written: an error names the file.
    pub(super) fn flush(&self, rec: &RecordingStream) -> anyhow::Result<()> {
        rec.flush_blocking()
            .with_context(|| format!("cannot write {}", self.shared.path.display()))
    }

    /// Writes everything `rec` was given, then ends the file (its end marker and footer):
    /// an error names the file. `rec` sends nothing to it afterwards.
    pub(super) fn close(&self, rec: &RecordingStream) -> anyhow::Result<()> {
        self.flush(rec)?;
        let path = self.shared.path.display();
        self.shared
            .end()
            .map_err(|e| anyhow::anyhow!("cannot end {path}: {e}"))
    }
}

/// Encodes and writes every message until the stream ends, then the footer: the first error.
fn write_all(
    mut encoder: Encoder<std::io::BufWriter<std::fs::File>>,
    rx: Receiver<Command>,
) -> Result<(), String> {
    let mut failed: Option<String> = None;
    for cmd in rx {
        match cmd {
            Command::Send(msg) => {
                if failed.is_none()
                    && let Err(e) = encoder.append(&msg)
                {
                    failed = Some(e.to_string());
                }
            }
            Command::Flush(done) => {
                if failed.is_none()
                    && let Err(e) = encoder.flush_blocking()
                {
                    failed = Some(e.to_string());
                }
                let _ = done.send(failed.clone().map_or(Ok(()), Err));
            }
        }
    }
    if let Some(e) = failed {
        return Err(e);
    }
    encoder
        .finish()
        .and_then(|()| encoder.flush_blocking())
        .map_err(|e| e.to_string())
}

impl LogSink for RrdFileSink {
    fn send(&self, msg: LogMsg) {
        // Once the file is closed nothing more is written; a writer that stopped keeps its
        // error for the next flush.
        if let Some(tx) = lock(&self.shared.tx).as_ref() {
            let _ = tx.send(Command::Send(msg));
        }
    }

    fn flush_blocking(&self, timeout: Duration) -> Result<(), SinkFlushError> {
        let (done, wait) = sync_channel(1);
        let stopped = || SinkFlushError::Failed {
            message: "its writer stopped".into(),
        };
        match lock(&self.shared.tx).as_ref() {
            // Closed: everything was written (or the close returned why not).
            None => return Ok(()),
            Some(tx) => tx.send(Command::Flush(done)).map_err(|_| stopped())?,
        }
        match wait.recv_timeout(timeout) {
            Ok(Ok(())) => Ok(()),
            Ok(Err(message)) => Err(SinkFlushError::Failed { message }),
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => Err(SinkFlushError::Timeout),
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => Err(stopped()),
        }
    }

    fn defers_finalization_to_shutdown(&self) -> bool {
        true
    }
}
