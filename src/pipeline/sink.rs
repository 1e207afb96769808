//! Where logged rows go: kept in memory ([`KeepRows`], for comparing and tuning) or streamed
//! to files as they are produced (the `run` CSVs), so that a long flight's memory stays
//! bounded.

use super::Row;
use crate::error::Result;

/// Takes the logged rows of a flight, lane by lane, in time order.
pub trait RowSink {
    /// The row of lane `lane` (index in lane order) at one logged instant.
    fn push(&mut self, lane: usize, row: &Row) -> Result<()>;
}

/// Keeps every logged row in memory, one list per lane.
#[derive(Debug, Clone, Default)]
pub struct KeepRows {
    /// One list of rows per lane.
    pub lanes: Vec<Vec<Row>>,
}

impl KeepRows {
    /// An empty log for `lanes` lanes.
    pub fn new(lanes: usize) -> Self {
        KeepRows {
            lanes: vec![Vec::new(); lanes],
        }
    }
}

impl RowSink for KeepRows {
    fn push(&mut self, lane: usize, row: &Row) -> Result<()> {
        if self.lanes.len() <= lane {
            self.lanes.resize(lane + 1, Vec::new());
        }
        self.lanes[lane].push(*row);
        Ok(())
    }
}

/// Counts the rows of each lane and forwards them: what `run.json` reports of a streamed log.
pub struct Counted<'a, S: RowSink + ?Sized> {
    inner: &'a mut S,
    /// Rows forwarded per lane.
    pub counts: Vec<u64>,
}

impl<'a, S: RowSink + ?Sized> Counted<'a, S> {
    /// Count what goes to `inner`.
    pub fn new(inner: &'a mut S, lanes: usize) -> Self {
        Counted {
            inner,
            counts: vec![0; lanes],
        }
    }
}

impl<S: RowSink + ?Sized> RowSink for Counted<'_, S> {
    fn push(&mut self, lane: usize, row: &Row) -> Result<()> {
        if self.counts.len() <= lane {
            self.counts.resize(lane + 1, 0);
        }
        self.counts[lane] += 1;
        self.inner.push(lane, row)
    }
}
