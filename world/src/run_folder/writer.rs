//! The run folder's writer threads: one formats each tick's records into
//! `trajectory.csv`, `events.csv` and `metrics.csv`, one into `run.mcap`; each
//! writes them out in whole ticks, at least every [`FLUSH_EVERY`], while the
//! loop flies on. Ticks reach them in batches (at most [`BATCH_TICKS`] ticks,
//! [`BATCH_ROWS`] rows or [`BATCH_WAIT`] old). At most [`IN_FLIGHT`] ticks wait
//! for either: a slow disk holds the loop back rather than fill memory.

use crate::run_folder::mcap::{McapLog, McapSpec};
use anyhow::{anyhow, Context, Result};
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{sync_channel, RecvTimeoutError, SyncSender};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};
use uavca_common::engine::world_core::Records;
use uavca_common::record::rows::{
    push_event_row, push_metric_row, push_trajectory_row, EVENTS_HEADER, METRICS_HEADER, TRAJECTORY_HEADER,
};
use uavca_common::score::plot_trace::PlotTrace;
use uavca_common::score::summary::LiveViewStats;
use uavca_common::Scenario;

/// The longest wall time a flown tick waits in memory before it is on disk.
pub const FLUSH_EVERY: Duration = Duration::from_millis(500);
/// Buffered text beyond which the files are written out early [bytes].
const FLUSH_BYTES: usize = 4 << 20;
/// Ticks handed to the writer and not yet formatted, at most (about: in
/// batches of up to [`BATCH_TICKS`]).
pub const IN_FLIGHT: usize = 64;
/// Ticks handed over to the writer threads at once: each hand-over may wake
/// them, which at hundreds of ticks a second costs the agents' cores more
/// than the writing.
const BATCH_TICKS: usize = 16;
/// Rows beyond which a batch is handed over before it has [`BATCH_TICKS`] ticks.
const BATCH_ROWS: usize = 4096;
/// The longest wall time a tick waits in a batch before it is handed over.
const BATCH_WAIT: Duration = Duration::from_millis(100);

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

/// One share of the writing, done on its own thread.
trait Lane: Send + 'static {
    fn append(&mut self, records: &Records) -> Result<()>;
    /// Text waiting to be written [bytes].
    fn buffered(&self) -> usize;
    fn flush(&mut self) -> Result<()>;
    /// Writes out the rest; what the lane hands back.
    fn close(self: Box<Self>) -> Result<Closed>;
}

/// What a lane hands back when it closes: the CSV lane the plot trace, the
/// MCAP lane the live view's counts (with `--live`).
#[derive(Default)]
struct Closed {
    trace: Option<PlotTrace>,
    live_view: Option<LiveViewStats>,
}

/// The three CSV files, and the plot trace.
struct CsvLane {
    trajectory: Stream,
    events: Stream,
    metrics: Stream,
    trace: PlotTrace,
}

impl Lane for CsvLane {
    fn append(&mut self, records: &Records) -> Result<()> {
        records.rows.iter().for_each(|r| push_trajectory_row(&mut self.trajectory.buf, r));
        records.events.iter().for_each(|e| push_event_row(&mut self.events.buf, e));
        records.samples.iter().for_each(|s| push_metric_row(&mut self.metrics.buf, s));
        self.trace.keep(records);
        Ok(())
    }

    fn buffered(&self) -> usize {
        self.trajectory.buf.len() + self.events.buf.len() + self.metrics.buf.len()
    }

    fn flush(&mut self) -> Result<()> {
        self.trajectory.flush()?;
        self.events.flush()?;
        self.metrics.flush()
    }

    fn close(mut self: Box<Self>) -> Result<Closed> {
        self.flush()?;
        Ok(Closed { trace: Some(self.trace), live_view: None })
    }
}

/// The MCAP log.
struct McapLane(Box<dyn McapLog>);

impl Lane for McapLane {
    fn append(&mut self, records: &Records) -> Result<()> {
        self.0.put_records(&records.rows, &records.samples, &records.events)
    }

    fn buffered(&self) -> usize {
        // The MCAP writer closes a chunk itself when it is full.
        0
    }

    fn flush(&mut self) -> Result<()> {
        self.0.flush()
    }

    fn close(self: Box<Self>) -> Result<Closed> {
        let mut log = self.0;
        log.flush()?;
        Ok(Closed { trace: None, live_view: log.finish()? })
    }
}

/// A lane's thread, fed one batch of ticks' records at a time.
struct LaneThread {
    tx: Option<SyncSender<Arc<Vec<Records>>>>,
    thread: Option<JoinHandle<Result<Closed>>>,
}

impl LaneThread {
    fn start(name: &str, mut lane: Box<dyn Lane>) -> Result<Self> {
        let (tx, rx) = sync_channel::<Arc<Vec<Records>>>(IN_FLIGHT / BATCH_TICKS);
        let thread = std::thread::Builder::new()
            .name(name.into())
            .spawn(move || -> Result<Closed> {
                let mut flushed = Instant::now();
                loop {
                    match rx.recv_timeout(FLUSH_EVERY) {
                        Ok(batch) => batch.iter().try_for_each(|records| lane.append(records))?,
                        Err(RecvTimeoutError::Timeout) => {}
                        Err(RecvTimeoutError::Disconnected) => return lane.close(),
                    }
                    if flushed.elapsed() >= FLUSH_EVERY || lane.buffered() >= FLUSH_BYTES {
                        lane.flush()?;
                        flushed = Instant::now();
                    }
                }
            })
            .with_context(|| format!("starting the run folder's {name} thread"))?;
        Ok(LaneThread { tx: Some(tx), thread: Some(thread) })
    }

    /// Hands over one batch; if the thread has stopped (a write failed), its error.
    fn send(&mut self, records: Arc<Vec<Records>>) -> Result<()> {
        match self.tx.as_ref().map(|tx| tx.send(records)) {
            Some(Ok(())) => Ok(()),
            _ => Err(self.join().err().unwrap_or_else(|| anyhow!("the run folder's writer stopped"))),
        }
    }

    fn join(&mut self) -> Result<Closed> {
        self.tx = None;
        let thread = self.thread.take().ok_or_else(|| anyhow!("the run folder's writer already ended"))?;
        thread.join().map_err(|_| anyhow!("a run folder writer thread panicked"))?
    }
}

impl Drop for LaneThread {
    /// A folder dropped unfinished (an aborted run) still gets every tick it
    /// was handed. An error here follows the one that aborted the run (the
    /// other lane's write failed first, on the same disk), already reported.
    fn drop(&mut self) {
        if self.thread.is_some() {
            if let Err(e) = self.join() {
                tracing::debug!("{e:#}");
            }
        }
    }
}

/// The writer threads of a run folder: the CSV files and the MCAP log, each
/// on its own, so both overlap the loop (and each other) where cores are free.
pub struct FolderWriter {
    lanes: Vec<LaneThread>,
    /// Ticks not yet handed over, their rows, and when the first of them came.
    batch: Vec<Records>,
    rows: usize,
    since: Instant,
}

impl FolderWriter {
    /// Creates the record files in `dir` (the MCAP log at `mcap`, as `spec` says) and starts the threads.
    pub fn start(dir: &Path, scenario: &Scenario, mcap: &Path, spec: &McapSpec) -> Result<Self> {
        let csv = CsvLane {
            trajectory: Stream::create(dir.join("trajectory.csv"), TRAJECTORY_HEADER)?,
            events: Stream::create(dir.join("events.csv"), EVENTS_HEADER)?,
            metrics: Stream::create(dir.join("metrics.csv"), METRICS_HEADER)?,
            trace: PlotTrace::for_scenario(scenario),
        };
        let log = McapLane(crate::run_folder::mcap::create(mcap, scenario, spec)?);
        Ok(FolderWriter {
            lanes: vec![
                LaneThread::start("run-folder-csv", Box::new(csv))?,
                LaneThread::start("run-folder-mcap", Box::new(log))?,
            ],
            batch: Vec::with_capacity(BATCH_TICKS),
            rows: 0,
            since: Instant::now(),
        })
    }

    /// Takes one tick's records; hands the batch to every thread once it is
    /// full or old. If a thread has stopped (a write failed), its error.
    pub fn send(&mut self, records: Records) -> Result<()> {
        if records.is_empty() {
            return Ok(());
        }
        if self.batch.is_empty() {
            self.since = Instant::now();
        }
        self.rows += records.rows.len() + records.samples.len() + records.events.len();
        self.batch.push(records);
        if self.batch.len() >= BATCH_TICKS || self.rows >= BATCH_ROWS || self.since.elapsed() >= BATCH_WAIT {
            self.hand_over()?;
        }
        Ok(())
    }

    /// Hands the batch so far to every thread.
    fn hand_over(&mut self) -> Result<()> {
        if self.batch.is_empty() {
            return Ok(());
        }
        self.rows = 0;
        let batch = Arc::new(std::mem::replace(&mut self.batch, Vec::with_capacity(BATCH_TICKS)));
        self.lanes.iter_mut().try_for_each(|lane| lane.send(batch.clone()))
    }

    /// Ends the threads once they have written everything; the plot trace,
    /// and the live view's counts if it had one.
    pub fn finish(mut self) -> Result<(PlotTrace, Option<LiveViewStats>)> {
        self.hand_over()?;
        let mut ends = Closed::default();
        let mut first_error = None;
        for lane in &mut self.lanes {
            match lane.join() {
                Ok(c) => {
                    ends.trace = ends.trace.or(c.trace);
                    ends.live_view = ends.live_view.or(c.live_view);
                }
                Err(e) => first_error = first_error.or(Some(e)),
            }
        }
        match (first_error, ends.trace) {
            (Some(e), _) => Err(e),
            (None, Some(t)) => Ok((t, ends.live_view)),
            (None, None) => Err(anyhow!("the run folder's CSV writer left no plot trace")),
        }
    }
}

impl Drop for FolderWriter {
    /// A folder dropped unfinished (an aborted run) hands over its last
    /// batch, so that its threads write every tick they were given.
    fn drop(&mut self) {
        if let Err(e) = self.hand_over() {
            tracing::debug!("{e:#}");
        }
    }
}
