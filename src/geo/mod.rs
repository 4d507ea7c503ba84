//! Module `geo` (see the crate docs).
