//! The run folder's writer thread: it formats each tick's records into
//! `trajectory.csv`, `events.csv`, `metrics.csv` and `run.mcap` and writes
//! them out in whole ticks, at least every [`FLUSH_EVERY`], while the loop
//! flies on. At most [`IN_FLIGHT`] ticks wait for it: a slow disk holds the
//! loop back rather than fill memory.

use crate::mcap_log::McapLog;
use anyhow::{anyhow, Context, Result};
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{sync_channel, RecvTimeoutError, SyncSender};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};
use uavca_common::plot_trace::PlotTrace;
use uavca_common::record::{
    push_event_row, push_metric_row, push_trajectory_row, EVENTS_HEADER, METRICS_HEADER, TRAJECTORY_HEADER,
};
use uavca_common::world_core::Records;
use uavca_common::Scenario;

/// The longest wall time a flown tick waits in memory before it is on disk.
pub const FLUSH_EVERY: Duration = Duration::from_millis(500);
/// Buffered text beyond which the files are written out early [bytes].
const FLUSH_BYTES: usize = 4 << 20;
/// Ticks handed to the writer and not yet formatted, at most.
pub const IN_FLIGHT: usize = 64;

/// One record file, appended to in whole ticks.
struct Stream {
    path: PathBuf,
    file: File,
    buf: String,
}

impl Stream {
    fn create(path: PathBuf, header: &str) -> Result<Self> {
        let file = File::create(&path).with_context(|| format!("creating {}", path.display()))?;
        Ok(Stream { path, file, buf: format!("{header}\n") })
    }

    /// One `write` per flush, of whole lines: a crash leaves whole ticks behind.
    fn flush(&mut self) -> Result<()> {
        self.file.write_all(self.buf.as_bytes()).with_context(|| format!("writing {}", self.path.display()))?;
        self.buf.clear();
        Ok(())
    }
}

/// The files of a run folder and the plot trace, owned by the writer thread.
struct Files {
    trajectory: Stream,
    events: Stream,
    metrics: Stream,
    mcap: McapLog,
    trace: PlotTrace,
    flushed: Instant,
}

impl Files {
    fn create(dir: &Path, scenario: &Scenario, mcap: &Path) -> Result<Self> {
        Ok(Files {
            trajectory: Stream::create(dir.join("trajectory.csv"), TRAJECTORY_HEADER)?,
            events: Stream::create(dir.join("events.csv"), EVENTS_HEADER)?,
            metrics: Stream::create(dir.join("metrics.csv"), METRICS_HEADER)?,
            mcap: McapLog::create(mcap, scenario)?,
            trace: PlotTrace::for_scenario(scenario),
            flushed: Instant::now(),
        })
    }

    fn append(&mut self, records: &Records) -> Result<()> {
        records.rows.iter().for_each(|r| push_trajectory_row(&mut self.trajectory.buf, r));
        records.events.iter().for_each(|e| push_event_row(&mut self.events.buf, e));
        records.samples.iter().for_each(|s| push_metric_row(&mut self.metrics.buf, s));
        self.mcap.put_records(&records.rows, &records.events)?;
        self.trace.keep(records);
        let buffered = self.trajectory.buf.len() + self.events.buf.len() + self.metrics.buf.len();
        if buffered >= FLUSH_BYTES {
            self.flush()?;
        }
        Ok(())
    }

    fn flush_if_due(&mut self) -> Result<()> {
        if self.flushed.elapsed() >= FLUSH_EVERY {
            self.flush()?;
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<()> {
        self.trajectory.flush()?;
        self.events.flush()?;
        self.metrics.flush()?;
        self.mcap.flush()?;
        self.flushed = Instant::now();
        Ok(())
    }

    /// Writes out the rest and completes the MCAP file; the trace is for the plots.
    fn close(mut self) -> Result<PlotTrace> {
        self.flush()?;
        self.mcap.finish()?;
        Ok(self.trace)
    }
}

/// The writer thread, fed one batch of records at a time.
pub struct FolderWriter {
    tx: Option<SyncSender<Records>>,
    thread: Option<JoinHandle<Result<PlotTrace>>>,
}

impl FolderWriter {
    /// Creates the record files in `dir` (the MCAP log at `mcap`) and starts the thread.
    pub fn start(dir: &Path, scenario: &Scenario, mcap: &Path) -> Result<Self> {
        let mut files = Files::create(dir, scenario, mcap)?;
        let (tx, rx) = sync_channel::<Records>(IN_FLIGHT);
        let thread = std::thread::Builder::new()
            .name("run-folder".into())
            .spawn(move || -> Result<PlotTrace> {
                loop {
                    match rx.recv_timeout(FLUSH_EVERY) {
                        Ok(records) => files.append(&records)?,
                        Err(RecvTimeoutError::Timeout) => {}
                        Err(RecvTimeoutError::Disconnected) => return files.close(),
                    }
                    files.flush_if_due()?;
                }
            })
            .context("starting the run folder's writer thread")?;
        Ok(FolderWriter { tx: Some(tx), thread: Some(thread) })
    }

    /// Hands over one batch. If the thread has stopped (a write failed), its error.
    pub fn send(&mut self, records: Records) -> Result<()> {
        if records.is_empty() {
            return Ok(());
        }
        let sent = self.tx.as_ref().map(|tx| tx.send(records));
        match sent {
            Some(Ok(())) => Ok(()),
            _ => Err(self.join().err().unwrap_or_else(|| anyhow!("the run folder's writer stopped"))),
        }
    }

    /// Ends the thread once it has written everything; the plot trace.
    pub fn finish(mut self) -> Result<PlotTrace> {
        self.join()
    }

    fn join(&mut self) -> Result<PlotTrace> {
        self.tx = None;
        let thread = self.thread.take().ok_or_else(|| anyhow!("the run folder's writer already ended"))?;
        thread.join().map_err(|_| anyhow!("the run folder's writer thread panicked"))?
    }
}

impl Drop for FolderWriter {
    /// A folder dropped unfinished (an aborted run) still gets every tick it was handed.
    fn drop(&mut self) {
        if self.thread.is_some() {
            if let Err(e) = self.join() {
                tracing::warn!("{e:#}");
            }
        }
    }
}
