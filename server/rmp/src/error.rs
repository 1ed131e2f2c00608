//! Errors of the teleoperation crate; each names what was wrong and what was expected.

/// Everything that can go wrong building or running a follower.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A configuration value, or a robot that does not fit the configuration (the key names it).
    #[error(transparent)]
    Config(#[from] kinecorr_config::ConfigError),
    /// A leader message that does not fit the leader.
    #[error("leader message: {0}")]
    Leader(String),
    /// From the correspondence library (URDF, graphs).
    #[error(transparent)]
    Correspondence(#[from] kinecorr_correspondence::Error),
}

impl Error {
    /// A configuration error.
    pub fn config(key: impl AsRef<str>, message: impl AsRef<str>) -> Self {
        Error::Config(kinecorr_config::ConfigError::key(key, message))
    }
}

/// The crate's result.
pub type Result<T> = std::result::Result<T, Error>;
