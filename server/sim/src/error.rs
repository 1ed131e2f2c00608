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
    /// A physics setting is out of range or names something unknown.
    #[error("invalid physics config {key}: {message}")]
    Config {
        /// The key.
        key: String,
        /// What was expected.
        message: String,
    },
    /// From the correspondence library (URDF, configurations).
    #[error(transparent)]
    Model(#[from] kinecorr_correspondence::Error),
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, Error>;
