//! The live viewer's end of a stream (`run --spawn`): Rerun's gRPC sink behind a queue and a
//! thread of its own, so that a viewer which goes away costs only the viewer its messages.
//!
//! In one stream with the file, Rerun's `GrpcSink` held up the file too: a viewer closed in
//! the middle of the run stopped draining its connection, `GrpcSink::send` then blocked for
//! good, and so did every message after it, the file's included. The run never ended. Here
//! the stream hands the viewer's messages to a bounded queue without waiting: when the queue
//! is full (a viewer gone or far behind), the viewer misses them, once with a warning, and the
//! files are written whole all the same. A flush waits for the viewer a few seconds at most.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{SyncSender, sync_channel};
use std::time::Duration;

use rerun::external::re_log_types::LogMsg;
use rerun::sink::{GrpcSink, LogSink, SinkFlushError};

/// Messages the viewer may fall behind by before it misses some.
const QUEUE: usize = 4096;
/// How long a flush waits for the viewer.
const FLUSH_WAIT: Duration = Duration::from_secs(5);

enum Msg {
    Send(LogMsg),
    Flush(SyncSender<()>),
}

/// Streams to a viewer at `uri` without ever holding up the stream's other sinks.
pub(super) struct LiveSink {
    /// `None` when the thread could not be started.
    tx: Option<SyncSender<Msg>>,
    missed: AtomicBool,
}

impl LiveSink {
    pub(super) fn new(uri: super::ViewerUri) -> Self {
        let (tx, rx) = sync_channel::<Msg>(QUEUE);
        // The sink is made on the thread that sends to it, which may be blocked for good by
        // a viewer that went away: it is never joined, and ends with the process.
        let spawned = std::thread::Builder::new()
            .name("suspviz-viewer".into())
            .spawn(move || {
                let grpc = GrpcSink::new(uri);
                for msg in rx {
                    match msg {
                        Msg::Send(m) => grpc.send(m),
                        Msg::Flush(done) => {
                            let _ = grpc.flush_blocking(FLUSH_WAIT);
                            let _ = done.send(());
                        }
                    }
                }
            });
        if let Err(e) = &spawned {
            eprintln!("warning: cannot stream to the viewer ({e}); the files are written");
        }
        Self {
            tx: spawned.ok().map(|_| tx),
            missed: AtomicBool::new(false),
        }
    }

    fn miss(&self) {
        self.missed.store(true, Ordering::Relaxed);
        // Once per run, whichever of its streams finds out first.
        static WARNED: AtomicBool = AtomicBool::new(false);
        if !WARNED.swap(true, Ordering::Relaxed) {
            eprintln!(
                "warning: the viewer went away or fell behind and misses part of the run; the files are written whole"
            );
        }
    }
}

impl LogSink for LiveSink {
    fn send(&self, msg: LogMsg) {
        // Full (the viewer gone or far behind) or its thread gone: the viewer misses it.
        if let Some(tx) = &self.tx
            && tx.try_send(Msg::Send(msg)).is_err()
        {
            self.miss();
        }
    }

    /// Waits for the viewer a few seconds at most, and never fails: the files are what the
    /// run must write.
    fn flush_blocking(&self, timeout: Duration) -> Result<(), SinkFlushError> {
        if self.missed.load(Ordering::Relaxed) {
            return Ok(());
        }
        let (done, wait) = sync_channel(1);
        let queued = (self.tx.as_ref()).is_some_and(|tx| tx.try_send(Msg::Flush(done)).is_ok());
        if queued && wait.recv_timeout(timeout.min(FLUSH_WAIT)).is_err() {
            self.miss();
        }
        Ok(())
    }
}
