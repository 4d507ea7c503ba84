//! Figures of a run (placeholder).
