//! The session service behind `kinecorr serve`: decodes requests, runs each session's batch of
//! envs, encodes replies. Transport-free, so the protocol's error handling is testable without
//! Zenoh; `serve_cmd` wires it to a queryable.

use std::collections::HashMap;
use std::time::{Duration, Instant};

use kinecorr_correspondence::KinematicModel;
use kinecorr_motion::{Motion, RetargetingConfig};
use kinecorr_protocol::{
    self as protocol, ErrorReply, Inspected, Observations, Opened, Reply, Request, Stepped, codes,
};
use kinecorr_task::{BatchEnv, TERMS, TaskConfig};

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

/// What every session is built from.
pub struct Assets {
    /// The task config sessions start from.
    pub task: TaskConfig,
    /// The task config as TOML, for per-session overrides.
    pub task_toml: toml::Table,
    /// The reference clip.
    pub motion: Motion,
    /// The robot.
    pub model: KinematicModel,
    /// The robot's URDF.
    pub urdf: urdf_rs::Robot,
    /// Calibration and retargeting settings.
    pub retargeting: RetargetingConfig,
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
}

fn error(code: u32, fatal: bool, message: impl Into<String>) -> Reply {
    Reply::Error(ErrorReply {
        code,
        fatal,
        message: message.into(),
    })
}

fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// The Inspected reply for snapshots of `batch`'s envs.
fn inspected(batch: &BatchEnv, indices: &[usize], snaps: &[kinecorr_task::Snapshot]) -> Inspected {
    let cal = &batch.shared().reference.calibration;
    let flat = |edges: &[[usize; 2]]| edges.iter().flatten().map(|&i| i as u32).collect();
    let xyz = |v: &nalgebra::Vector3<f64>| [v.x as f32, v.y as f32, v.z as f32];
    let mut out = Inspected {
        envs: if indices.is_empty() {
            (0..batch.num_envs() as u32).collect()
        } else {
            indices.iter().map(|&i| i as u32).collect()
        },
        steps: Vec::new(),
        frame: Vec::new(),
        base: Vec::new(),
        q: Vec::new(),
        d_c: Vec::new(),
        reference_base: Vec::new(),
        robot_nodes: Vec::new(),
        reference_nodes: Vec::new(),
        robot_edges: flat(&cal.robot.topology().edges),
        reference_edges: flat(&cal.human.topology().edges),
        pairs: cal
            .correspondence()
            .pairs
            .iter()
            .flat_map(|&(i, a)| [i as u32, a as u32])
            .collect(),
    };
    for s in snaps {
        out.steps.push(s.steps as u32);
        out.frame.push(s.frame as u32);
        let (t, r) = (s.base.translation.vector, s.base.rotation);
        out.base.extend(xyz(&t));
        out.base
            .extend([r.i as f32, r.j as f32, r.k as f32, r.w as f32]);
        out.q.extend(s.q.iter().map(|&v| v as f32));
        out.d_c.push(s.d_c as f32);
        out.reference_base.extend(xyz(&s.reference_base));
        out.robot_nodes.extend(s.robot_nodes.iter().flat_map(xyz));
        out.reference_nodes
            .extend(s.reference_nodes.iter().flat_map(xyz));
    }
    out
}

impl Service {
    /// A service with no sessions.
    pub fn new(assets: Assets, limits: Limits) -> Self {
        Self {
            assets,
            limits,
            sessions: HashMap::new(),
            next_id: 1,
        }
    }

    /// Envs that can still be opened.
    pub fn capacity(&self) -> usize {
        (self.limits.max_sessions - self.sessions.len().min(self.limits.max_sessions))
            * self.limits.max_envs_per_session
    }

    /// Frees sessions whose lease ran out; returns their ids.
    pub fn expire(&mut self) -> Vec<u64> {
        let lease = self.limits.lease;
        let gone: Vec<u64> = self
            .sessions
            .iter()
            .filter(|(_, s)| s.last_seen.elapsed() > lease)
            .map(|(id, _)| *id)
            .collect();
        for id in &gone {
            self.sessions.remove(id);
            tracing::info!(session = id, "lease expired: session freed");
        }
        gone
    }

    /// Handles one request's bytes; always returns a reply's bytes.
    pub fn handle(&mut self, bytes: &[u8]) -> Vec<u8> {
        protocol::encode(&self.reply(bytes))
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
        let request: Request = match protocol::decode(bytes) {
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
                    Ok(out) => Reply::Stepped(Stepped {
                        observation: out.observation,
                        reward: out.reward,
                        terms: out.terms,
                        terminated: out.terminated.iter().map(|&b| b as u8).collect(),
                        truncated: out.truncated.iter().map(|&b| b as u8).collect(),
                        final_observation: out.final_observation,
                    }),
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
        let task = if o.task_overrides.trim().is_empty() {
            self.assets.task.clone()
        } else {
            let over: toml::Table = match toml::from_str(&o.task_overrides) {
                Ok(t) => t,
                Err(e) => {
                    return error(
                        codes::BAD_REQUEST,
                        false,
                        format!("task_overrides is not TOML: {e}"),
                    );
                }
            };
            let mut merged = self.assets.task_toml.clone();
            merge(&mut merged, over);
            match TaskConfig::from_toml_str(
                &toml::to_string(&merged).unwrap_or_default(),
                "task_overrides",
            ) {
                Ok(t) => t,
                Err(e) => return error(codes::BAD_REQUEST, false, e.to_string()),
            }
        };
        let a = &self.assets;
        let batch = match BatchEnv::new(
            task,
            &a.motion,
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
            terms: TERMS.iter().map(|t| t.to_string()).collect(),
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
