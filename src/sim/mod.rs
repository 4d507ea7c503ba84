//! Module `sim` (see the crate docs).
