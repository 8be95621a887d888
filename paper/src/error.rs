//! Why the paper's experiments could not be run or written.

use std::path::PathBuf;

/// A failure of `stepflex paper`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PaperError {
    /// A case's plant could not be built or diverged.
    #[error("{case}: {source}")]
    Case {
        /// The case (model, start, support, diameter, speed).
        case: String,
        #[source]
        source: plant::PlantError,
    },
    /// A setting is out of range.
    #[error("invalid {name}: {message}")]
    Invalid { name: &'static str, message: String },
    /// An output could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The worker pool could not start.
    #[error("cannot start the worker threads: {0}")]
    Threads(String),
}
