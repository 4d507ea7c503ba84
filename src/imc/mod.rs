//! Module `imc` (see the crate docs).
