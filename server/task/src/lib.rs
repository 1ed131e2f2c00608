//! The H1 imitation task (the paper's Sec. 3, inverse RL): batched rapier environments that
//! follow a retargeted human walk and are rewarded by exp(-d_C / sigma), plus optional shaping
//! terms whose weights are configuration.
//!
//! # Layout
//! - [`derive`]: what a humanoid's task needs that its URDF does not state (legs, rest pose,
//!   pelvis height, ground contacts, gains), derived when no config names it.
//! - [`config`]: the task file (physics, reward weights, termination, episodes, randomisation).
//! - [`library`]: the clips a server imitates, sharing one calibration.
//! - [`reference`]: the calibrated person and the retargeted robot trajectory per control step.
//! - [`reward`]: the reward terms.
//! - [`env`]: one environment (reset with reference state initialisation, step, observation).
//! - [`batch`]: N envs stepped in parallel with auto-reset.
//! - [`survival`]: how long a retargeted reference stays up under the PD with no policy.
//! - [`contract`]: what a policy trained on the task needs to run elsewhere (joint order, PD,
//!   rates, actions, the observation term by term, the reference).

#![warn(missing_docs)]

pub mod batch;
pub mod config;
pub mod contract;
pub mod derive;
pub mod env;
pub mod error;
pub mod library;
pub mod reference;
pub mod reward;
pub mod survival;

pub use batch::{BatchEnv, StepOutput};
pub use config::{ActionOffset, ResetPhase, TaskConfig};
pub use env::{
    Clip, EnvParams, Evaluation, ExternalState, OBSERVATION, ObservationTerm, Snapshot, Termination,
};
pub use error::{Error, Result};
pub use library::{Library, ReferenceKey};
pub use reward::{TERM_COUNT, TERMS};
