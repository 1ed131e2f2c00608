//! The Kinecorr imitation server as a library, the way mini-redis keeps `server::run` in its
//! library: `kinecorr serve` is a thin main over it.
//!
//! # Layout
//! - [`service`]: sessions of batched envs, leases and limits, on encoded requests (no
//!   transport: the Rust tests call it on bytes).
//! - [`assets`]: what every session is built from (task, clips, robot, retargeting).
//! - [`references`]: the retargeted references sessions share, and the job that builds them.
//! - `replies`: the task's results as protocol replies (the step record on the wire).
//! - `external`: another simulator's states, from an `Evaluate` request to the task's.
//! - [`server`]: the service on a Zenoh session (queryable, client liveliness, announcement).
//! - [`net`]: the Zenoh configuration of every `kinecorr` process (loopback unless told).
//! - [`error`]: what can go wrong starting or running a server.

#![warn(missing_docs)]

pub mod assets;
pub mod error;
mod external;
pub mod net;
pub mod references;
mod replies;
pub mod server;
pub mod service;

pub use assets::Assets;
pub use error::{Error, Result};
pub use references::{BuiltReferences, ReferenceJob};
pub use service::{Limits, Service};
