//! Errors of building and configuring a simulated robot.

/// What can go wrong.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The description cannot be simulated as given.
    #[error("cannot simulate {model}: {message}")]
    Unsupported {
        /// The model's name.
        model: String,
        /// Which link or joint, and why.
        message: String,
    },
    /// A physics setting that is out of range or does not fit the robot.
    #[error(transparent)]
    Config(#[from] kinecorr_config::ConfigError),
    /// From the correspondence library (URDF, configurations).
    #[error(transparent)]
    Model(#[from] kinecorr_correspondence::Error),
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, Error>;
