//! Errors of the correspondence library; each names the file, joint or key that was wrong.

use std::path::PathBuf;

/// Everything that can go wrong while loading embodiments or configuring the matcher.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A description file could not be read from disk.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file that was asked for.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The URDF text is not valid URDF.
    #[error("malformed URDF {origin}: {message}")]
    MalformedUrdf {
        /// File path, or `<string>` for in-memory text.
        origin: String,
        /// What the parser said.
        message: String,
    },
    /// The URDF parsed but describes no usable kinematic tree.
    #[error("invalid kinematic tree in {origin}: {message}")]
    InvalidTree {
        /// File path, or the model name.
        origin: String,
        /// Which link or joint is at fault, and why.
        message: String,
    },
    /// A configuration that cannot be read, parsed or used.
    #[error(transparent)]
    Config(#[from] kinecorr_config::ConfigError),
    /// A graph ended up with no nodes.
    #[error("embodiment graph of {model} has no nodes")]
    EmptyGraph {
        /// The model's name.
        model: String,
    },
    /// A configuration vector does not fit the model.
    #[error("configuration of {model}: expected {expected} joint coordinates, got {got}")]
    ConfigurationLength {
        /// The model's name.
        model: String,
        /// What the model needs.
        expected: usize,
        /// What was given.
        got: usize,
    },
    /// A configuration holds non-finite numbers.
    #[error("configuration of {model}: {message}")]
    InvalidConfiguration {
        /// The model's name.
        model: String,
        /// Which coordinate is wrong.
        message: String,
    },
    /// A joint name that the model does not have.
    #[error("unknown joint {name:?} in {model}")]
    UnknownJoint {
        /// The model's name.
        model: String,
        /// The name that was asked for.
        name: String,
    },
    /// A graph the matcher cannot place: a single node, or parts with no link between them.
    #[error("{side} graph cannot be matched: {found}; expected {expected}")]
    Unmatchable {
        /// `expert` or `learner`.
        side: &'static str,
        /// What the graph holds.
        found: String,
        /// What the matcher needs.
        expected: &'static str,
    },
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, Error>;
