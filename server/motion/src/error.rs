//! Errors of motion loading, calibration and retargeting; each names the file, line or joint.

use std::path::PathBuf;

/// What can go wrong with a motion.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file asked for.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// A BVH file is malformed; `line` is 1-based.
    #[error("{origin}:{line}: {message}")]
    Bvh {
        /// File path or `<string>`.
        origin: String,
        /// Line of the problem.
        line: usize,
        /// What was wrong and what was expected.
        message: String,
    },
    /// A DeepMimic motion is malformed or does not fit its skeleton.
    #[error("{origin}: {message}")]
    DeepMimic {
        /// File path or `<string>`.
        origin: String,
        /// What was wrong and what was expected.
        message: String,
    },
    /// A motion, calibration or retargeting setting is out of range or names something unknown.
    #[error("invalid {what}: {message}")]
    Invalid {
        /// The setting or object at fault.
        what: String,
        /// What was wrong and what was expected.
        message: String,
    },
    /// A configuration that cannot be read, parsed or used.
    #[error(transparent)]
    Config(#[from] kinecorr_config::ConfigError),
    /// From the correspondence library (URDF, graphs, configuration).
    #[error(transparent)]
    Correspondence(#[from] kinecorr_correspondence::Error),
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, Error>;

pub(crate) fn invalid(what: impl Into<String>, message: impl Into<String>) -> Error {
    Error::Invalid {
        what: what.into(),
        message: message.into(),
    }
}
