//! The Kinecorr imitation server as a library, the way mini-redis keeps `server::run` in its
//! library: `kinecorr serve` is a thin main over it.
//!
//! # Layout
//! - [`service`]: sessions of batched envs, leases, limits and the shared references, on
//!   encoded requests (no transport: the Rust tests call it on bytes).
//! - [`server`]: the service on a Zenoh session (queryable, client liveliness, announcement).
//! - [`net`]: the Zenoh configuration of every `kinecorr` process (loopback unless told).

pub mod net;
pub mod server;
pub mod service;

pub use service::{Assets, Limits, ReferenceJob, Service};
