//! Module `formation` (see the crate docs).
