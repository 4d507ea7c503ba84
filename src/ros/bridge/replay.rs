//! Drops DDS samples delivered a second time.
//!
//! When a DDS reader loses and re-discovers a writer (a missed participant lease on
//! a loaded host), RustDDS may deliver the writer's kept history again: a bridge
//! would then resend old requests (LOAD, the get-in-formation START) to a vehicle
//! in the middle of a mission. A replayed sample keeps its writer and sequence
//! number, so remembering the highest sequence number handled per writer is enough.
//! A coordinator that resends a request publishes a new sample (a new sequence
//! number), which still goes through.

use std::collections::BTreeMap;

/// Most writers remembered; beyond it the map is cleared (at worst one replay
/// gets through), so a graph with many short-lived publishers cannot grow it.
const MAX_WRITERS: usize = 256;

/// Highest sequence number handled per writer.
#[derive(Debug, Clone)]
pub struct ReplayFilter<K> {
    last: BTreeMap<K, i64>,
}

impl<K: Ord> Default for ReplayFilter<K> {
    fn default() -> Self {
        Self {
            last: BTreeMap::new(),
        }
    }
}

impl<K: Ord> ReplayFilter<K> {
    /// Whether the sample `sequence` of `writer` is new (and records it); false for
    /// a sample at or below the highest one already handled from that writer.
    pub fn is_new(&mut self, writer: K, sequence: i64) -> bool {
        match self.last.get_mut(&writer) {
            Some(last) if sequence <= *last => false,
            Some(last) => {
                *last = sequence;
                true
            }
            None => {
                if self.last.len() >= MAX_WRITERS {
                    self.last.clear();
                }
                self.last.insert(writer, sequence);
                true
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replayed_samples_are_dropped_per_writer() {
        let mut f = ReplayFilter::default();
        assert!(f.is_new(1u8, 1));
        assert!(f.is_new(1, 2));
        assert!(f.is_new(2, 1), "another writer has its own numbers");
        assert!(!f.is_new(1, 1), "a replay of an old sample");
        assert!(!f.is_new(1, 2), "a replay of the last sample");
        assert!(f.is_new(1, 3));
        assert!(!f.is_new(2, 1));
    }

    #[test]
    fn the_writer_table_is_bounded() {
        let mut f = ReplayFilter::default();
        for w in 0..(MAX_WRITERS as u32 + 10) {
            assert!(f.is_new(w, 5));
        }
        assert!(f.last.len() <= MAX_WRITERS);
    }
}
