//! The `.rrd` writer of the time series: Rerun's own encoder, with its footer (the index the
//! viewer and `rerun rrd` read for random access), on a thread of its own, but without
//! compression.
//!
//! Rerun's `FileSink` always LZ4-compresses every chunk, on its one writer thread, and with
//! the default outputs that thread is the run's last: LZ4 was 11 % of the run's CPU, the
//! largest single part of what the outputs add to the bare run. Written as encoded, the
//! default run takes 0.83 of the time and `timeseries.rrd` is 1.9 times as large (the samples
//! are noise-like doubles; README, "Speed"). The stream header names the encoding, and every
//! reader of the format (the viewer, `rerun rrd`, `rerun-sdk`) decodes either.
//!
//! Unlike `FileSink`, a failed write is not only logged: the next flush reports it. Only a
//! failure while ending the stream (its footer, after the last flush) is a warning, as in
//! `FileSink`.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::time::Duration;

use rerun::external::re_log_encoding::{EncodingOptions, rrd::Encoder};
use rerun::external::re_log_types::LogMsg;
use rerun::sink::{LogSink, SinkFlushError};

enum Command {
    Send(LogMsg),
    Flush(SyncSender<Result<(), String>>),
}

/// Writes every message sent to it into one uncompressed `.rrd` file; dropping it ends the
/// stream (the end marker and the footer) and waits for the file to be complete.
pub struct RawFileSink {
    tx: std::sync::Mutex<Option<SyncSender<Command>>>,
    handle: std::sync::Mutex<Option<std::thread::JoinHandle<Result<(), String>>>>,
    path: PathBuf,
}

impl RawFileSink {
    pub fn new(path: &Path) -> anyhow::Result<Self> {
        let file = std::fs::File::create(path)?;
        let encoder = Encoder::new_eager(
            re_build_info::CrateVersion::LOCAL,
            EncodingOptions::PROTOBUF_UNCOMPRESSED,
            std::io::BufWriter::with_capacity(1 << 20, file),
        )?;
        let (tx, rx) = sync_channel(1024);
        let target = path.display().to_string();
        let handle = std::thread::Builder::new()
            .name("suspviz-rrd-writer".into())
            .spawn(move || write_all(encoder, rx, &target))?;
        Ok(Self {
            tx: std::sync::Mutex::new(Some(tx)),
            handle: std::sync::Mutex::new(Some(handle)),
            path: path.to_path_buf(),
        })
    }

    /// Ends the stream and waits for the file: the first error met while writing, if any.
    fn close(&self) -> Result<(), String> {
        self.tx.lock().unwrap_or_else(|p| p.into_inner()).take();
        match self.handle.lock().unwrap_or_else(|p| p.into_inner()).take() {
            Some(h) => h
                .join()
                .unwrap_or_else(|_| Err("the .rrd writer panicked".into())),
            None => Ok(()),
        }
    }
}

fn write_all(
    mut encoder: Encoder<std::io::BufWriter<std::fs::File>>,
    rx: Receiver<Command>,
    target: &str,
) -> Result<(), String> {
    let mut failed: Option<String> = None;
    for cmd in rx {
        match cmd {
            Command::Send(msg) => {
                if failed.is_none()
                    && let Err(e) = encoder.append(&msg)
                {
                    failed = Some(format!("cannot write {target}: {e}"));
                }
            }
            Command::Flush(done) => {
                let r = match &failed {
                    Some(e) => Err(e.clone()),
                    None => encoder
                        .flush_blocking()
                        .map_err(|e| format!("cannot write {target}: {e}")),
                };
                let _ = done.send(r);
            }
        }
    }
    if let Some(e) = failed {
        return Err(e);
    }
    encoder
        .finish()
        .and_then(|()| encoder.flush_blocking())
        .map_err(|e| format!("cannot end {target}: {e}"))
}

impl LogSink for RawFileSink {
    fn send(&self, msg: LogMsg) {
        if let Some(tx) = self.tx.lock().unwrap_or_else(|p| p.into_inner()).as_ref() {
            // A writer that stopped keeps its error for the next flush.
            let _ = tx.send(Command::Send(msg));
        }
    }

    fn flush_blocking(&self, timeout: Duration) -> Result<(), SinkFlushError> {
        let (done, wait) = sync_channel(1);
        let sent = self
            .tx
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .as_ref()
            .is_some_and(|tx| tx.send(Command::Flush(done)).is_ok());
        let stopped = || SinkFlushError::Failed {
            message: format!("the writer of {} stopped", self.path.display()),
        };
        if !sent {
            return Err(stopped());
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

impl Drop for RawFileSink {
    fn drop(&mut self) {
        if let Err(e) = self.close() {
            eprintln!("warning: {e}");
        }
    }
}
