//! The session service: decodes requests, runs each session's batch of envs, encodes replies.
//! Transport-free, so the protocol's error handling is testable without Zenoh; `server.rs` wires
//! it to a queryable.

use kinecorr_config::TomlConfig;
use std::collections::HashMap;
use std::sync::Arc;
use std::time::{Duration, Instant};

use kinecorr_correspondence::KinematicModel;
use kinecorr_motion::{Motion, RetargetingConfig};
use kinecorr_protocol::{
    self as protocol, ErrorReply, Inspected, Observations, Opened, Reply, Request, Stepped, codes,
};
use kinecorr_task::{BatchEnv, Library, ReferenceKey, TaskConfig, reference::Reference};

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
    /// The clips sessions imitate (the first is the default), sharing one calibration.
    pub library: Arc<Library>,
    /// The robot.
    pub model: KinematicModel,
    /// The robot's URDF.
    pub urdf: urdf_rs::Robot,
    /// Calibration and retargeting settings.
    pub retargeting: RetargetingConfig,
}

/// References kept beyond those open sessions use.
const MAX_CACHED_REFERENCES: usize = 8;

impl Assets {
    /// The task config with `overrides` (TOML, as an `Open` carries them) merged over it.
    pub fn task_with(&self, overrides: &str) -> Result<TaskConfig, String> {
        if overrides.trim().is_empty() {
            return Ok(self.task.clone());
        }
        let over: toml::Table =
            toml::from_str(overrides).map_err(|e| format!("task_overrides is not TOML: {e}"))?;
        let mut merged = self.task_toml.clone();
        merge(&mut merged, over);
        TaskConfig::from_toml_str(
            &toml::to_string(&merged).unwrap_or_default(),
            "task_overrides",
        )
        .map_err(|e| e.to_string())
    }

    /// A batch of `num_envs` as a session with `overrides` would get one (its references built
    /// here, not cached): what `kinecorr contract` reads the task off.
    pub fn batch(&self, overrides: &str, num_envs: usize, seed: u64) -> anyhow::Result<BatchEnv> {
        let task = self.task_with(overrides).map_err(anyhow::Error::msg)?;
        let clips = BatchEnv::build_clips(&task, &self.library, &self.retargeting)?;
        Ok(BatchEnv::with_clips(
            task,
            clips,
            self.model.clone(),
            self.urdf.clone(),
            &self.retargeting,
            num_envs,
            seed,
        )?)
    }

    /// Parses and checks the task config and retargeting settings (TOML text, `origin` naming
    /// each in errors) and the robot's URDF, and calibrates the named clips (the first is the
    /// default; the others need its skeleton).
    pub fn new(
        (task_text, task_origin): (&str, &str),
        (retarget_text, retarget_origin): (&str, &str),
        (urdf_text, urdf_origin): (&str, &str),
        clips: Vec<(String, Motion)>,
    ) -> anyhow::Result<Self> {
        let task = TaskConfig::from_toml_str(task_text, task_origin)?;
        let task_toml: toml::Table = kinecorr_config::parse(task_text, task_origin)?;
        let retargeting = RetargetingConfig::from_toml_str(retarget_text, retarget_origin)?;
        let (urdf, warning) =
            kinecorr_correspondence::kinematics::read_urdf(urdf_text, urdf_origin)?;
        if let Some(w) = warning {
            tracing::warn!("{w}");
        }
        let model = KinematicModel::from_urdf(&urdf, urdf_origin)?;
        let library = Arc::new(Library::new(clips, &model, &retargeting)?);
        // The served config must name served clips.
        library.select(&task)?;
        Ok(Self {
            task,
            task_toml,
            library,
            model,
            urdf,
            retargeting,
        })
    }
}

/// What building an `Open`'s missing references needs, taken from the service so that the
/// build runs unlocked.
pub struct ReferenceJob {
    /// The reference cache's keys still missing.
    pub keys: Vec<ReferenceKey>,
    library: Arc<Library>,
    retargeting: RetargetingConfig,
}

/// References a [`ReferenceJob`] built, by key (None where the build failed: the `Open` then
/// says why).
pub type BuiltReferences = Vec<(ReferenceKey, Option<Reference>)>;

impl ReferenceJob {
    /// Retargets each missing clip.
    pub fn build(&self) -> BuiltReferences {
        self.keys
            .iter()
            .map(|&k| (k, self.library.build_reference(k, &self.retargeting).ok()))
            .collect()
    }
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
    /// Retargeted references by [`Library::reference_key`]: built once, shared by every session
    /// whose config gives the same key.
    references: HashMap<ReferenceKey, Arc<Reference>>,
}

fn error(code: u32, fatal: bool, message: impl Into<String>) -> Reply {
    Reply::Error(ErrorReply {
        code,
        fatal,
        message: message.into(),
    })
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
    let cal = batch.shared().calibration();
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
        clip: snaps.iter().map(|s| s.clip as u32).collect(),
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
            references: HashMap::new(),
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
                    Ok(out) => {
                        let done = out
                            .terminated
                            .iter()
                            .zip(&out.truncated)
                            .map(|(a, b)| *a || *b);
                        let width = session.batch.observation_size();
                        let (final_envs, final_observation) =
                            Stepped::finals(&out.final_observation, done, width);
                        Reply::Stepped(Stepped {
                            observation: out.observation,
                            reward: out.reward,
                            terms: out.terms,
                            terminated: out.terminated.iter().map(|&b| b as u8).collect(),
                            truncated: out.truncated.iter().map(|&b| b as u8).collect(),
                            termination: out.termination,
                            phase: out.phase,
                            clip: out.clip,
                            final_envs,
                            final_observation,
                        })
                    }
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

    /// Caches `reference` under `key` (unless one is there already) and returns the cached one.
    fn keep_reference(&mut self, key: ReferenceKey, reference: Reference) -> Arc<Reference> {
        // Keep the cache small: forget references no open session uses.
        if self.references.len() >= MAX_CACHED_REFERENCES.max(self.assets.library.names().len()) {
            self.references.retain(|_, r| Arc::strong_count(r) > 1);
        }
        self.references
            .entry(key)
            .or_insert(Arc::new(reference))
            .clone()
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
            .filter(|key| !self.references.contains_key(key))
            .collect();
        if keys.is_empty() {
            return None;
        }
        Some(ReferenceJob {
            keys,
            library: library.clone(),
            retargeting: self.assets.retargeting.clone(),
        })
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
mod tests {
    //! The service on encoded bytes, with the real task (rapier worlds, the default walk): bad
    //! bytes of every kind get an error reply and leave every session as it was.

    use std::path::PathBuf;

    use kinecorr_protocol::{Close, Open, Step};

    use super::*;

    fn root() -> PathBuf {
        PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo test")).join("../..")
    }

    fn service(max_envs_per_session: usize) -> Service {
        let r = root();
        let read = |p: &str| std::fs::read_to_string(r.join(p)).unwrap();
        let dir = PathBuf::from(
            std::env::var("KINECORR_MOTION_DIR")
                .expect("KINECORR_MOTION_DIR is not set: run scripts/test.sh"),
        );
        let clip = |name: &str| {
            let motion = kinecorr_motion::load_deepmimic(
                dir.join(format!("{name}.txt")),
                dir.join("humanoid.urdf"),
                0.25,
            )
            .expect("the DeepMimic clips (scripts/test.sh fetches them)");
            (name.to_owned(), motion)
        };
        let assets = Assets::new(
            (&read("configs/h1_imitation.toml"), "h1_imitation.toml"),
            (&read("configs/retarget.toml"), "retarget.toml"),
            (&read("configs/robots/h1.urdf"), "h1.urdf"),
            vec![clip("humanoid3d_walk"), clip("humanoid3d_run")],
        )
        .expect("the shipped configs");
        Service::new(
            assets,
            Limits {
                max_sessions: 4,
                max_envs_per_session,
                max_message_bytes: 1 << 16,
                lease: Duration::from_secs(600),
            },
        )
    }

    fn golden() -> Vec<(String, Vec<u8>)> {
        let text = std::fs::read_to_string(root().join("tests/golden/protocol.json")).unwrap();
        let map: std::collections::BTreeMap<String, String> = serde_json::from_str(&text).unwrap();
        map.into_iter()
            .map(|(name, hex)| {
                let bytes = (0..hex.len())
                    .step_by(2)
                    .map(|i| u8::from_str_radix(&hex[i..i + 2], 16).unwrap())
                    .collect();
                (name, bytes)
            })
            .collect()
    }

    fn ask(s: &mut Service, request: &Request) -> Reply {
        protocol::decode(&s.handle(&protocol::encode(request))).expect("replies decode")
    }

    fn open(s: &mut Service, client: u64, num_envs: u32, seed: u64) -> Opened {
        let request = Request::Open(Open {
            protocol_version: protocol::PROTOCOL_VERSION,
            client,
            num_envs,
            seed,
            task_overrides: String::new(),
        });
        match ask(s, &request) {
            Reply::Opened(o) => o,
            other => panic!("open failed: {other:?}"),
        }
    }

    fn step_zeros(s: &mut Service, o: &Opened, client: u64) -> Stepped {
        let actions = vec![0.0; (o.num_envs * o.action_size) as usize];
        let request = Request::Step(Step {
            session: o.session,
            client,
            actions,
        });
        match ask(s, &request) {
            Reply::Stepped(st) => st,
            other => panic!("step failed: {other:?}"),
        }
    }

    fn error_of(reply: &[u8]) -> ErrorReply {
        match protocol::decode::<Reply>(reply).expect("replies decode") {
            Reply::Error(e) => e,
            other => panic!("expected an error reply, got {other:?}"),
        }
    }

    #[test]
    fn the_reported_allocation_request_is_a_malformed_reply_naming_the_field() {
        let mut s = service(8);
        let hex = "0000000002000000b97f69f7a7ef9a44020000000300d900000000000000000000740000";
        let bytes: Vec<u8> = (0..hex.len())
            .step_by(2)
            .map(|i| u8::from_str_radix(&hex[i..i + 2], 16).unwrap())
            .collect();
        let e = error_of(&s.handle(&bytes));
        assert_eq!((e.code, e.fatal), (codes::MALFORMED, false));
        assert!(
            e.message.contains("Open.task_overrides") && e.message.contains("limit"),
            "{}",
            e.message
        );
    }

    /// Every truncation and every single-byte change of every golden message, sent as a request:
    /// each gets a reply that decodes, valid opens are closed again, and a session opened before
    /// steps afterwards exactly like a fresh one.
    #[test]
    fn every_truncation_and_byte_change_of_the_golden_messages_gets_a_reply() {
        let mut s = service(4);
        let before = open(&mut s, 77, 2, 5);
        let (mut errors, mut valid) = (0usize, 0usize);
        let mut send =
            |s: &mut Service, bytes: &[u8]| match protocol::decode::<Reply>(&s.handle(bytes))
                .expect("every reply decodes")
            {
                Reply::Error(e) => {
                    assert!((codes::MALFORMED..=codes::INTERNAL).contains(&e.code));
                    assert_ne!(e.code, codes::INTERNAL, "{}", e.message);
                    errors += 1;
                }
                Reply::Opened(o) => {
                    let Ok(Request::Open(req)) = protocol::decode::<Request>(bytes) else {
                        panic!("only an open request opens a session")
                    };
                    let close = Request::Close(Close {
                        session: o.session,
                        client: req.client,
                    });
                    assert_eq!(ask(s, &close), Reply::Closed);
                    valid += 1;
                }
                _ => valid += 1,
            };
        // The golden open carries overrides that are not TOML; this one opens for real, so
        // its changed client and seed bytes open (and close) thousands of sessions.
        let opens = protocol::encode(&Request::Open(Open {
            protocol_version: protocol::PROTOCOL_VERSION,
            client: 0x0102030405060708,
            num_envs: 1,
            seed: 42,
            task_overrides: String::new(),
        }));
        let messages = golden().into_iter().map(|(_, m)| m).chain([opens]);
        for message in messages {
            for end in 0..message.len() {
                send(&mut s, &message[..end]);
            }
            for at in 0..message.len() {
                for b in 0..=255u8 {
                    if b != message[at] {
                        let mut changed = message.clone();
                        changed[at] = b;
                        send(&mut s, &changed);
                    }
                }
            }
        }
        assert!(
            errors > 100_000 && valid > 4_000,
            "{errors} errors, {valid} valid"
        );
        assert_eq!(
            s.sessions.len(),
            1,
            "only the session opened before is left"
        );
        let after = open(&mut s, 78, 2, 5);
        assert_eq!(after.observation, before.observation);
        assert_eq!(
            step_zeros(&mut s, &before, 77).observation,
            step_zeros(&mut s, &after, 78).observation
        );
    }

    /// Random bytes and random multi-byte mutations (changes, insertions, deletions, splices of
    /// two messages) of the golden messages, seeded: every one gets a reply that decodes and
    /// none is an internal error.
    #[test]
    fn random_and_mutated_bytes_get_replies() {
        let mut s = service(2);
        let golden: Vec<Vec<u8>> = golden().into_iter().map(|(_, m)| m).collect();
        let mut state = 0x9e3779b97f4a7c15u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for k in 0..20_000 {
            let bytes: Vec<u8> = if k % 4 == 0 {
                (0..next() % 200).map(|_| next() as u8).collect()
            } else {
                let mut m = golden[next() as usize % golden.len()].clone();
                for _ in 0..1 + next() % 4 {
                    let at = next() as usize % (m.len() + 1);
                    match next() % 4 {
                        0 if at < m.len() => m[at] = next() as u8,
                        1 => m.insert(at, next() as u8),
                        2 if at < m.len() => {
                            m.remove(at);
                        }
                        _ => {
                            let other = &golden[next() as usize % golden.len()];
                            let from = next() as usize % (other.len() + 1);
                            m.truncate(at);
                            m.extend_from_slice(&other[from..]);
                        }
                    }
                }
                m
            };
            match protocol::decode::<Reply>(&s.handle(&bytes)).expect("every reply decodes") {
                Reply::Error(e) => assert_ne!(e.code, codes::INTERNAL, "{}", e.message),
                Reply::Opened(o) => {
                    let Ok(Request::Open(r)) = protocol::decode::<Request>(&bytes) else {
                        panic!("only an open opens")
                    };
                    s.drop_client(r.client);
                    assert!(!s.sessions.contains_key(&o.session));
                }
                _ => {}
            }
        }
    }

    #[test]
    fn a_panic_while_handling_closes_that_session_only_and_the_server_goes_on() {
        let mut s = service(4);
        let a = open(&mut s, 1, 1, 3);
        let b = open(&mut s, 2, 1, 3);
        let poke = protocol::encode(&Request::Step(Step {
            session: a.session,
            client: 1,
            actions: vec![0.0; a.action_size as usize],
        }));
        let e = error_of(&s.handle_with(&poke, |_, _| panic!("injected failure")));
        assert_eq!((e.code, e.fatal), (codes::INTERNAL, true));
        assert!(e.message.contains("injected failure") && e.message.contains("closed"));
        let gone = error_of(&s.handle(&poke));
        assert_eq!(gone.code, codes::UNKNOWN_SESSION);
        // The other session steps as if nothing happened.
        let c = open(&mut s, 3, 1, 3);
        assert_eq!(
            step_zeros(&mut s, &b, 2).observation,
            step_zeros(&mut s, &c, 3).observation
        );
    }

    #[test]
    fn a_gone_client_loses_its_sessions_and_only_those() {
        let mut s = service(4);
        let a = open(&mut s, 1, 1, 3);
        let b = open(&mut s, 1, 1, 4);
        let c = open(&mut s, 2, 1, 3);
        let mut freed = s.drop_client(1);
        freed.sort_unstable();
        assert_eq!(freed, vec![a.session, b.session]);
        assert_eq!(s.sessions.len(), 1);
        step_zeros(&mut s, &c, 2);
        assert!(s.drop_client(99).is_empty());
    }

    #[test]
    fn sessions_with_one_config_share_one_reference() {
        let mut s = service(4);
        let a = open(&mut s, 1, 1, 3);
        let _b = open(&mut s, 2, 1, 4);
        assert_eq!(s.references.len(), 1);
        let longer = Request::Open(Open {
            protocol_version: protocol::PROTOCOL_VERSION,
            client: 3,
            num_envs: 1,
            seed: 1,
            task_overrides: "episode_length_s = 4.0".into(),
        });
        assert!(matches!(ask(&mut s, &longer), Reply::Opened(_)));
        assert_eq!(
            s.references.len(),
            2,
            "another episode length: another reference"
        );
        let shared = &s.sessions[&a.session].batch.shared().clips[0].reference;
        assert_eq!(Arc::strong_count(shared), 3, "the cache and two sessions");
    }

    #[test]
    fn a_session_imitates_the_clips_its_config_names() {
        let mut s = service(6);
        let open = |clips: &str| Open {
            protocol_version: protocol::PROTOCOL_VERSION,
            client: 1,
            num_envs: 6,
            seed: 2,
            task_overrides: format!("clips = {{ {clips} }}\n"),
        };
        let reply = open_with(&mut s, open(""));
        let Reply::Opened(one) = reply else {
            panic!("no clips named: the default clip: {reply:?}")
        };
        assert_eq!(one.clips, ["humanoid3d_walk"]);
        let Reply::Opened(two) =
            open_with(&mut s, open("humanoid3d_walk = 1.0, humanoid3d_run = 3.0"))
        else {
            panic!("two served clips")
        };
        assert_eq!(two.clips, ["humanoid3d_run", "humanoid3d_walk"]);
        assert_eq!(
            two.observation_size,
            one.observation_size + 2,
            "the clip, one-hot, joins the observation"
        );
        assert_eq!(s.references.len(), 2, "the walk's reference is shared");
        let mut seen = [0usize; 2];
        for _ in 0..60 {
            let Reply::Stepped(r) = ask(
                &mut s,
                &Request::Step(Step {
                    session: two.session,
                    client: 1,
                    actions: vec![0.0; 6 * two.action_size as usize],
                }),
            ) else {
                panic!("a step")
            };
            for c in r.clip {
                seen[c as usize] += 1;
            }
        }
        assert!(
            seen[0] > 0 && seen[1] > 0,
            "both clips are imitated: {seen:?}"
        );
        let Reply::Error(e) = open_with(&mut s, open("humanoid3d_moonwalk = 1.0")) else {
            panic!("an unknown clip is refused")
        };
        assert_eq!(e.code, codes::BAD_REQUEST);
        assert!(
            e.message.contains("clips.humanoid3d_moonwalk") && e.message.contains("humanoid3d_run"),
            "{}",
            e.message
        );
    }

    fn open_with(s: &mut Service, o: Open) -> Reply {
        ask(s, &Request::Open(o))
    }

    fn code(reply: &Reply) -> (u32, bool) {
        match reply {
            Reply::Error(e) => (e.code, e.fatal),
            other => panic!("expected an error reply, got {other:?}"),
        }
    }

    #[test]
    fn every_error_code_on_encoded_requests() {
        let mut s = service(4);
        let valid = Open {
            protocol_version: protocol::PROTOCOL_VERSION,
            client: 1,
            num_envs: 2,
            seed: 0,
            task_overrides: String::new(),
        };
        // 1 MALFORMED: bytes that are no request.
        assert_eq!(error_of(&s.handle(&[9, 9, 9])).code, codes::MALFORMED);
        // 2 TOO_LARGE: over the message limit (64 KiB here).
        assert_eq!(
            error_of(&s.handle(&vec![0; 1 << 17])).code,
            codes::TOO_LARGE
        );
        // 3 VERSION.
        let old = Open {
            protocol_version: 1,
            ..valid.clone()
        };
        assert_eq!(code(&open_with(&mut s, old)), (codes::VERSION, true));
        // 7 CAPACITY: too many envs, then too many sessions.
        let big = Open {
            num_envs: 5,
            ..valid.clone()
        };
        assert_eq!(code(&open_with(&mut s, big)), (codes::CAPACITY, false));
        let o = open(&mut s, 1, 2, 0);
        for k in 0..3 {
            open(&mut s, 10 + k, 1, k);
        }
        assert_eq!(
            code(&open_with(&mut s, valid.clone())),
            (codes::CAPACITY, false)
        );
        // 6 BAD_REQUEST: a wrong action count, NaN, overrides that are not TOML.
        let step = |actions: Vec<f32>, client| {
            Request::Step(Step {
                session: o.session,
                client,
                actions,
            })
        };
        assert_eq!(
            code(&ask(&mut s, &step(vec![0.0; 3], 1))),
            (codes::BAD_REQUEST, false)
        );
        let mut nan = vec![0.0; (o.num_envs * o.action_size) as usize];
        nan[4] = f32::NAN;
        assert_eq!(
            code(&ask(&mut s, &step(nan, 1))),
            (codes::BAD_REQUEST, false)
        );
        // 5 NOT_YOURS: another client's session.
        let zeros = vec![0.0; (o.num_envs * o.action_size) as usize];
        assert_eq!(
            code(&ask(&mut s, &step(zeros.clone(), 2))),
            (codes::NOT_YOURS, false)
        );
        // 4 UNKNOWN_SESSION: closed.
        ask(
            &mut s,
            &Request::Close(Close {
                session: o.session,
                client: 1,
            }),
        );
        assert_eq!(
            code(&ask(&mut s, &step(zeros, 1))),
            (codes::UNKNOWN_SESSION, true)
        );
        let toml = Open {
            task_overrides: "[reward\n".into(),
            ..valid
        };
        assert_eq!(code(&open_with(&mut s, toml)), (codes::BAD_REQUEST, false));
        // 8 INTERNAL: a_panic_while_handling_closes_that_session_only_and_the_server_goes_on.
    }

    #[test]
    fn leases_expire_on_the_clock_and_a_request_renews_them() {
        let mut s = service(2);
        let (a, b) = (open(&mut s, 1, 1, 0), open(&mut s, 2, 1, 0));
        let lease = Duration::from_secs(600);
        let start = Instant::now();
        assert!(s.expire_at(start + lease / 2).is_empty());
        // A request half a lease later renews a's lease; b's is not renewed.
        std::thread::sleep(Duration::from_millis(20));
        step_zeros(&mut s, &a, 1);
        assert_eq!(
            s.expire_at(start + lease + Duration::from_millis(10)),
            vec![b.session]
        );
        let gone = ask(
            &mut s,
            &Request::Step(Step {
                session: b.session,
                client: 2,
                actions: vec![0.0; b.action_size as usize],
            }),
        );
        assert_eq!(code(&gone), (codes::UNKNOWN_SESSION, true));
        step_zeros(&mut s, &a, 1);
        assert_eq!(s.expire_at(Instant::now() + lease * 2), vec![a.session]);
        assert_eq!(s.capacity(), 4 * 2, "every slot is free again");
    }

    #[test]
    fn a_new_configuration_s_reference_is_built_by_a_job_outside_the_service() {
        let mut s = service(2);
        let open = |overrides: &str| {
            protocol::encode(&Request::Open(Open {
                protocol_version: protocol::PROTOCOL_VERSION,
                client: 1,
                num_envs: 1,
                seed: 0,
                task_overrides: overrides.into(),
            }))
        };
        // Not an Open, or an Open whose reference is cached: nothing to build.
        assert!(s.reference_job(&[1, 2, 3]).is_none());
        let first = s.reference_job(&open("")).expect("nothing is cached yet");
        s.add_references(first.build());
        assert!(s.reference_job(&open("")).is_none());
        assert!(matches!(
            protocol::decode::<Reply>(&s.handle(&open(""))),
            Ok(Reply::Opened(_))
        ));
        // Another lookahead is another reference; a reward override is not.
        assert!(s.reference_job(&open("[reward]\nsigma = 1.0\n")).is_none());
        let other = s
            .reference_job(&open("reference_lookahead = [1, 10]\n"))
            .expect("a new key");
        assert_ne!(other.keys, first.keys);
        // A build that fails is left to the Open, which says why.
        s.add_references(vec![(other.keys[0], None)]);
        assert!(
            s.reference_job(&open("reference_lookahead = [1, 10]\n"))
                .is_some()
        );
    }
}
