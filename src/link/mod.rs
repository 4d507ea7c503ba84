//! Module `link` (see the crate docs).
