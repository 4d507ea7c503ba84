//! Module `imc` (see the crate docs).
pub mod json;
pub mod lsf;
pub mod xml;
