//! Errors of report writing: which file, and what went wrong.

use std::path::PathBuf;

/// A report file could not be produced.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReportError {
    #[error("cannot write {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot draw {plot}: {message}")]
    Plot { plot: &'static str, message: String },
    #[error("cannot serialise the summary: {0}")]
    Json(#[from] serde_json::Error),
}

/// Maps a plotting error of `plot` into a [`ReportError`].
pub(crate) fn plot_err<E: std::fmt::Display>(plot: &'static str) -> impl Fn(E) -> ReportError {
    move |e| ReportError::Plot {
        plot,
        message: e.to_string(),
    }
}
