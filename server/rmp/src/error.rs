//! Errors of the teleoperation crate; each names what was wrong and what was expected.

/// Everything that can go wrong building or running a follower.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A configuration value (the key names it).
    #[error("{key}: {message}")]
    Config {
        /// The key.
        key: String,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A leader message that does not fit the leader.
    #[error("leader message: {0}")]
    Leader(String),
    /// From the correspondence library (URDF, graphs).
    #[error(transparent)]
    Correspondence(#[from] kinecorr_correspondence::Error),
}

impl Error {
    /// A configuration error.
    pub fn config(key: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Config {
            key: key.into(),
            message: message.into(),
        }
    }
}

/// The crate's result.
pub type Result<T> = std::result::Result<T, Error>;
