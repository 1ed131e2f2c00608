//! Errors of the imitation task: bad actions, bad indices, bad configuration.

/// What can go wrong.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// An action batch of the wrong size.
    #[error("actions: expected {expected} values ({envs} envs x {per_env}), got {got}")]
    ActionShape {
        /// Values expected.
        expected: usize,
        /// Number of environments.
        envs: usize,
        /// Values per environment.
        per_env: usize,
        /// Values given.
        got: usize,
    },
    /// A NaN or infinite action value (rejected, never clamped).
    #[error("actions: env {env} joint {joint} is {value}; expected a finite number")]
    NonFiniteAction {
        /// Environment index.
        env: usize,
        /// Joint index within the action.
        joint: usize,
        /// The value.
        value: f32,
    },
    /// An environment index past the batch.
    #[error("env index {index} out of range: the batch has {envs} envs")]
    EnvIndex {
        /// The index asked for.
        index: usize,
        /// Batch size.
        envs: usize,
    },
    /// A configuration that cannot be read, parsed or used.
    #[error(transparent)]
    Config(#[from] kinecorr_config::ConfigError),
    /// A call's argument (not a config key) that is not valid.
    #[error("invalid {what}: {message}")]
    Argument {
        /// The argument.
        what: String,
        /// What it held and what was expected.
        message: String,
    },
    /// From the physics.
    #[error(transparent)]
    Sim(#[from] kinecorr_sim::Error),
    /// From motion loading, calibration or retargeting.
    #[error(transparent)]
    Motion(#[from] kinecorr_motion::Error),
    /// From the correspondence library.
    #[error(transparent)]
    Model(#[from] kinecorr_correspondence::Error),
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, Error>;

pub(crate) fn argument(what: impl Into<String>, message: impl Into<String>) -> Error {
    Error::Argument {
        what: what.into(),
        message: message.into(),
    }
}
