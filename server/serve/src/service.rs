//! The session service: decodes requests, runs each session's batch of envs, encodes replies.
//! Transport-free, so the protocol's error handling is testable without Zenoh; `server.rs` wires
//! it to a queryable. What sessions are built from is in `assets.rs`, the shared references in
//! `references.rs`, the replies in `replies.rs`.

use std::collections::HashMap;
use std::sync::Arc;
use std::time::{Duration, Instant};

use kinecorr_protocol::{self as protocol, Observations, Opened, Reply, Request, codes};
use kinecorr_task::{BatchEnv, ReferenceKey, TaskConfig, reference::Reference};

use crate::assets::Assets;
use crate::external::external_states;
use crate::references::{BuiltReferences, ReferenceCache, ReferenceJob};
use crate::replies::{error, evaluated, inspected, stepped};

/// Server limits.
#[derive(Clone, Debug)]
pub struct Limits {
    /// Sessions open at once.
    pub max_sessions: usize,
    /// Envs in one session.
    pub max_envs_per_session: usize,
    /// Largest request, bytes.
    pub max_message_bytes: usize,
    /// A session without requests for this long is freed.
    pub lease: Duration,
}

struct Session {
    client: u64,
    batch: BatchEnv,
    last_seen: Instant,
}

/// All sessions of one server.
pub struct Service {
    assets: Assets,
    limits: Limits,
    sessions: HashMap<u64, Session>,
    next_id: u64,
    /// The references sessions share.
    references: ReferenceCache,
}

/// Runs `f`, turning a panic into its message.
fn contain_panics<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).map_err(|p| {
        p.downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| p.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic with no message".into())
    })
}

impl Service {
    /// A service with no sessions.
    pub fn new(assets: Assets, limits: Limits) -> Self {
        Self {
            assets,
            limits,
            sessions: HashMap::new(),
            next_id: 1,
            references: ReferenceCache::default(),
        }
    }

    /// Envs that can still be opened.
    pub fn capacity(&self) -> usize {
        (self.limits.max_sessions - self.sessions.len().min(self.limits.max_sessions))
            * self.limits.max_envs_per_session
    }

    /// Frees every session of `client` (Zenoh reported it gone); returns their ids.
    pub fn drop_client(&mut self, client: u64) -> Vec<u64> {
        let gone: Vec<u64> = self
            .sessions
            .iter()
            .filter(|(_, s)| s.client == client)
            .map(|(id, _)| *id)
            .collect();
        for id in &gone {
            self.sessions.remove(id);
            tracing::info!(session = id, "its client is gone: session freed");
        }
        gone
    }

    /// Frees sessions whose lease ran out; returns their ids.
    pub fn expire(&mut self) -> Vec<u64> {
        self.expire_at(Instant::now())
    }

    /// Frees sessions whose lease had run out at `now` (a clock the tests move on).
    pub fn expire_at(&mut self, now: Instant) -> Vec<u64> {
        let lease = self.limits.lease;
        let gone: Vec<u64> = self
            .sessions
            .iter()
            .filter(|(_, s)| now.saturating_duration_since(s.last_seen) > lease)
            .map(|(id, _)| *id)
            .collect();
        for id in &gone {
            self.sessions.remove(id);
            tracing::info!(session = id, "lease expired: session freed");
        }
        gone
    }

    /// Handles one request's bytes; always returns a reply's bytes. A panic while handling is
    /// caught here and answered with a fatal internal error: the session the request named (its
    /// state may be half-updated) is closed, every other session is untouched.
    pub fn handle(&mut self, bytes: &[u8]) -> Vec<u8> {
        self.handle_with(bytes, Self::reply)
    }

    /// [`Self::handle`] with another request handler (tests give one that panics).
    pub fn handle_with(&mut self, bytes: &[u8], reply: fn(&mut Self, &[u8]) -> Reply) -> Vec<u8> {
        let reply = contain_panics(|| reply(self, bytes)).unwrap_or_else(|panic| {
            let session = protocol::decode_bounded::<Request>(bytes, self.limits.max_message_bytes)
                .ok()
                .and_then(|r| r.session());
            if let Some(id) = session {
                self.sessions.remove(&id);
            }
            tracing::error!(?session, "request handling panicked: {panic}");
            let closed = if session.is_some() {
                "; the session is closed"
            } else {
                ""
            };
            error(
                codes::INTERNAL,
                true,
                format!("the server failed on this request ({panic}){closed}"),
            )
        });
        protocol::encode(&reply)
    }

    fn reply(&mut self, bytes: &[u8]) -> Reply {
        if bytes.len() > self.limits.max_message_bytes {
            return error(
                codes::TOO_LARGE,
                false,
                format!(
                    "request of {} bytes; the limit is {}",
                    bytes.len(),
                    self.limits.max_message_bytes
                ),
            );
        }
        let request: Request = match protocol::decode_bounded(bytes, self.limits.max_message_bytes)
        {
            Ok(r) => r,
            Err(e) => {
                return error(
                    codes::MALFORMED,
                    false,
                    format!("undecodable request ({} bytes): {e}", bytes.len()),
                );
            }
        };
        match request {
            Request::Open(o) => self.open(o),
            Request::Step(s) => match self.session(s.session, s.client) {
                Err(r) => r,
                Ok(session) => match session.batch.step(&s.actions) {
                    Ok(out) => Reply::Stepped(stepped(out, session.batch.observation_size())),
                    Err(
                        e @ (kinecorr_task::Error::ActionShape { .. }
                        | kinecorr_task::Error::NonFiniteAction { .. }),
                    ) => error(codes::BAD_REQUEST, false, e.to_string()),
                    Err(e) => {
                        let id = s.session;
                        self.sessions.remove(&id);
                        tracing::error!(session = id, "step failed: {e}; session closed");
                        error(
                            codes::INTERNAL,
                            true,
                            format!("step failed: {e}; the session is closed"),
                        )
                    }
                },
            },
            Request::Reset(r) => match self.session(r.session, r.client) {
                Err(reply) => reply,
                Ok(session) => {
                    let indices: Vec<usize> = if r.envs.is_empty() {
                        (0..session.batch.num_envs()).collect()
                    } else {
                        r.envs.iter().map(|&i| i as usize).collect()
                    };
                    match session.batch.reset(&indices, None, None) {
                        Ok(()) => Reply::Observations(Observations {
                            observation: session.batch.observations(),
                        }),
                        Err(e) => error(codes::BAD_REQUEST, false, e.to_string()),
                    }
                }
            },
            Request::Inspect(r) => match self.session(r.session, r.client) {
                Err(reply) => reply,
                Ok(session) => {
                    let indices: Vec<usize> = r.envs.iter().map(|&i| i as usize).collect();
                    match session.batch.snapshots(&indices) {
                        Ok(snaps) => Reply::Inspected(inspected(&session.batch, &indices, &snaps)),
                        Err(e) => error(codes::BAD_REQUEST, false, e.to_string()),
                    }
                }
            },
            Request::Evaluate(r) => match self.session(r.session, r.client) {
                Err(reply) => reply,
                Ok(session) => {
                    let indices: Vec<usize> = r.envs.iter().map(|&i| i as usize).collect();
                    match external_states(&r, session.batch.action_size()) {
                        Err(e) => error(codes::BAD_REQUEST, false, e),
                        Ok(states) => match session.batch.evaluate(&indices, &states) {
                            Ok((observation, out)) => {
                                Reply::Evaluated(evaluated(observation, &out))
                            }
                            Err(e) => error(codes::BAD_REQUEST, false, e.to_string()),
                        },
                    }
                }
            },
            Request::Close(c) => match self.session(c.session, c.client) {
                Err(reply) => reply,
                Ok(_) => {
                    self.sessions.remove(&c.session);
                    tracing::info!(session = c.session, "closed by its client");
                    Reply::Closed
                }
            },
        }
    }

    /// The session for a request, refreshing its lease; or the error reply.
    // The error is the reply itself, sent at once: boxing it would only add an allocation.
    #[allow(clippy::result_large_err)]
    fn session(&mut self, id: u64, client: u64) -> Result<&mut Session, Reply> {
        match self.sessions.get_mut(&id) {
            None => Err(error(
                codes::UNKNOWN_SESSION,
                true,
                format!(
                    "no session {id} (never opened, closed, or its lease expired): open a new one"
                ),
            )),
            Some(s) if s.client != client => Err(error(
                codes::NOT_YOURS,
                false,
                format!("session {id} belongs to another client"),
            )),
            Some(s) => {
                s.last_seen = Instant::now();
                Ok(s)
            }
        }
    }

    /// The task config of a session: the server's, with `overrides` (TOML) merged over it.
    fn task_of(&self, overrides: &str) -> Result<TaskConfig, String> {
        self.assets.task_with(overrides)
    }

    /// Caches `reference` under `key` and returns the cached one.
    fn keep_reference(&mut self, key: ReferenceKey, reference: Reference) -> Arc<Reference> {
        let clips = self.assets.library.names().len();
        self.references.keep(key, reference, clips)
    }

    /// For an `Open` whose configuration has no reference yet, the work of building it, to be
    /// done without holding the service (retargeting takes about 0.4 s, during which other
    /// clients' requests would wait); None for any other request.
    pub fn reference_job(&self, bytes: &[u8]) -> Option<ReferenceJob> {
        // Only an Open is decoded here; every other request is decoded once, by `handle`.
        if !Request::is_open(bytes) || bytes.len() > self.limits.max_message_bytes {
            return None;
        }
        let Ok(Request::Open(o)) = protocol::decode_bounded(bytes, self.limits.max_message_bytes)
        else {
            return None;
        };
        let task = self.task_of(&o.task_overrides).ok()?;
        let library = &self.assets.library;
        let keys: Vec<ReferenceKey> = library
            .select(&task)
            .ok()?
            .into_iter()
            .map(|(k, _)| library.reference_key(&task, k))
            .filter(|key| !self.references.contains(key))
            .collect();
        if keys.is_empty() {
            return None;
        }
        Some(ReferenceJob::new(
            keys,
            library.clone(),
            self.assets.retargeting.clone(),
        ))
    }

    /// Caches the references a [`ReferenceJob`] built; a failed build is left to the `Open`
    /// itself, which reports the error.
    pub fn add_references(&mut self, built: BuiltReferences) {
        for (key, reference) in built {
            if let Some(r) = reference {
                self.keep_reference(key, r);
            }
        }
    }

    fn open(&mut self, o: protocol::Open) -> Reply {
        if o.protocol_version != protocol::PROTOCOL_VERSION {
            return error(
                codes::VERSION,
                true,
                format!(
                    "protocol version {}; this server speaks {}",
                    o.protocol_version,
                    protocol::PROTOCOL_VERSION
                ),
            );
        }
        if o.num_envs == 0 || o.num_envs as usize > self.limits.max_envs_per_session {
            return error(
                codes::CAPACITY,
                false,
                format!(
                    "{} envs asked; a session may have 1 to {}",
                    o.num_envs, self.limits.max_envs_per_session
                ),
            );
        }
        self.expire();
        if self.sessions.len() >= self.limits.max_sessions {
            return error(
                codes::CAPACITY,
                false,
                format!(
                    "{} sessions open; the limit is {}",
                    self.sessions.len(),
                    self.limits.max_sessions
                ),
            );
        }
        let task = match self.task_of(&o.task_overrides) {
            Ok(t) => t,
            Err(message) => return error(codes::BAD_REQUEST, false, message),
        };
        let library = self.assets.library.clone();
        let clips = BatchEnv::clips_of(&task, &library, |key| {
            if let Some(r) = self.references.get(&key) {
                return Ok(r.clone());
            }
            let built = library.build_reference(key, &self.assets.retargeting)?;
            Ok(self.keep_reference(key, built))
        });
        let clips = match clips {
            Ok(c) => c,
            Err(e) => return error(codes::BAD_REQUEST, false, e.to_string()),
        };
        let a = &self.assets;
        let batch = match BatchEnv::with_clips(
            task,
            clips,
            a.model.clone(),
            a.urdf.clone(),
            &a.retargeting,
            o.num_envs as usize,
            o.seed,
        ) {
            Ok(b) => b,
            Err(e) => return error(codes::BAD_REQUEST, false, e.to_string()),
        };
        let id = self.next_id;
        self.next_id += 1;
        let opened = Opened {
            session: id,
            num_envs: batch.num_envs() as u32,
            observation_size: batch.observation_size() as u32,
            action_size: batch.action_size() as u32,
            episode_steps: batch.shared().config.episode_steps() as u32,
            control_dt: batch.shared().config.physics.control_dt(),
            terms: kinecorr_task::reward::names().map(String::from).collect(),
            clips: batch
                .shared()
                .clips
                .iter()
                .map(|c| c.name.clone())
                .collect(),
            lease_s: self.limits.lease.as_secs_f64(),
            observation: batch.observations(),
        };
        tracing::info!(
            session = id,
            envs = o.num_envs,
            seed = o.seed,
            overrides = !o.task_overrides.is_empty(),
            "session opened"
        );
        self.sessions.insert(
            id,
            Session {
                client: o.client,
                batch,
                last_seen: Instant::now(),
            },
        );
        Reply::Opened(opened)
    }
}

#[cfg(test)]
mod tests;
