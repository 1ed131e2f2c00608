//! Errors of the server library: each names what was wrong and what was expected (the CLI adds
//! its own context on top; sessions' errors go to clients as protocol replies instead).

/// What can go wrong starting or running a server.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A network setting refused (an endpoint beyond loopback without TLS or the flag, a TLS
    /// endpoint without certificates) or a Zenoh config that cannot be built from it.
    #[error("{0}")]
    Network(String),
    /// Zenoh failed to open a session or declare a key: what was being done, and Zenoh's words.
    #[error("{what}: {message}")]
    Zenoh {
        /// What was being done.
        what: String,
        /// What Zenoh said.
        message: String,
    },
    /// Task overrides (an `Open`'s TOML) that are not a valid task config.
    #[error("{0}")]
    Overrides(String),
    /// A config the server was started with.
    #[error(transparent)]
    Config(#[from] kinecorr_config::ConfigError),
    /// From the task (clips, references, batches).
    #[error(transparent)]
    Task(#[from] kinecorr_task::Error),
    /// From motion loading, calibration or retargeting.
    #[error(transparent)]
    Motion(#[from] kinecorr_motion::Error),
    /// From the correspondence library (the robot's URDF).
    #[error(transparent)]
    Model(#[from] kinecorr_correspondence::Error),
}

impl Error {
    /// A Zenoh failure while doing `what`.
    pub(crate) fn zenoh(what: impl Into<String>, e: impl std::fmt::Display) -> Self {
        Self::Zenoh {
            what: what.into(),
            message: e.to_string(),
        }
    }
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, Error>;
