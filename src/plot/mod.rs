//! Figures of a formation run, like the thesis's: trajectories over the
//! planned paths with markers at events, distance to master against the
//! constraint band `[d_ms - epsilon, d_ms + epsilon]` per slave, speeds and
//! progress over time. Written as SVG and PNG.
//!
//! Drawing works on a plain data model ([`RunData`]) that a bag
//! ([`from_bag::load_bag`]) or a JSON file ([`load_json`]) fills.

pub mod figures;
pub mod from_bag;
pub mod model;

use std::path::{Path, PathBuf};

pub use figures::{Figure, render_all};
pub use model::{MemberSeries, PlannedPath, RunData, RunEvent, StatusSample, Track, TrackSample};

use crate::bag::BagError;

/// Errors of the plot layer.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// Reading the bag failed.
    #[error(transparent)]
    Bag(#[from] BagError),
    /// A file operation failed.
    #[error("{0}: {1}")]
    Io(PathBuf, std::io::Error),
    /// The JSON input is not run data.
    #[error("{0}: not run data: {1}")]
    Json(PathBuf, serde_json::Error),
    /// plotters failed.
    #[error("drawing failed: {0}")]
    Draw(String),
}

/// Reads run data from JSON: a [`RunData`] object, or an object (such as a
/// demo summary) holding one under the key `run_data`.
pub fn load_json(path: &Path) -> Result<RunData, PlotError> {
    let text = std::fs::read_to_string(path).map_err(|e| PlotError::Io(path.to_path_buf(), e))?;
    parse_json(&text).map_err(|e| PlotError::Json(path.to_path_buf(), e))
}

/// Parses run data from JSON text (see [`load_json`]).
pub fn parse_json(text: &str) -> Result<RunData, serde_json::Error> {
    let value: serde_json::Value = serde_json::from_str(text)?;
    match value.get("run_data") {
        Some(inner) => serde_json::from_value(inner.clone()),
        None => serde_json::from_value(value),
    }
}

/// Loads run data from a bag folder, a `.mcap` file or a JSON file.
pub fn load(path: &Path) -> Result<RunData, PlotError> {
    if path.extension().is_some_and(|e| e == "json") {
        load_json(path)
    } else {
        from_bag::load_bag(path)
    }
}
