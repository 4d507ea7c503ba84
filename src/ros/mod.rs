//! Module `ros` (see the crate docs).
