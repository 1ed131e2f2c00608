//! Kinecorr's wire protocol (see `docs/protocol.md`): Zenoh key expressions and the request and
//! reply messages, serde structs encoded in bincode's classic layout: little-endian fixed-width
//! integers, a u32 tag before each enum variant, a u64 length before each sequence or string.
//! That layout lets the Python client read arrays with `numpy.frombuffer`, no per-element work.

#![warn(missing_docs)]

use serde::{Deserialize, Serialize};

/// Checked when a session is opened; a client speaking another version is refused.
pub const PROTOCOL_VERSION: u32 = 6;

/// Largest request the server decodes, bytes (configurable on the server; this is the default).
pub const DEFAULT_MAX_MESSAGE_BYTES: usize = 16 << 20;

/// Teleoperation by correspondence: leader and follower states.
pub mod teleop;

/// Key expressions: everything of server `id` lives under `kinecorr/<id>/`.
pub mod keys {
    /// Opening sessions (and server info).
    pub fn open(server: &str) -> String {
        format!("kinecorr/{server}/open")
    }
    /// Requests of every session (the session is named in the request). One key per server, not
    /// one per session: Zenoh 1.10 keeps a routing-table entry per key expression a client
    /// declared a querier on when the client disconnects without undeclaring it (about 1.6 KB
    /// each: `docs/benchmarks.md`), so per-session keys grew a long-running server without bound.
    pub fn session(server: &str) -> String {
        format!("kinecorr/{server}/session")
    }
    /// The queryable a server declares: all of its keys.
    pub fn server(server: &str) -> String {
        format!("kinecorr/{server}/**")
    }
    /// Liveliness token a client holds while it has a session on `server`: when Zenoh reports
    /// it gone (the client closed or died), the server frees that client's sessions at once.
    pub fn client(server: &str, client: u64) -> String {
        format!("kinecorr/clients/{server}/{client}")
    }
    /// What a server watches for its clients' tokens.
    pub fn clients(server: &str) -> String {
        format!("kinecorr/clients/{server}/*")
    }
    /// Liveliness token announcing a server; the last chunk is its free env capacity at start.
    pub fn announce(server: &str, capacity: usize) -> String {
        format!("kinecorr/announce/{server}/{capacity}")
    }
}

/// A request from a client.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Request {
    /// Open a session with its own envs.
    Open(Open),
    /// Step every env of a session.
    Step(Step),
    /// Reset some envs of a session.
    Reset(Reset),
    /// Close a session and free its envs.
    Close(Close),
    /// Describe envs of a session (evaluation, pictures); steps nothing.
    Inspect(Inspect),
    /// Score and observe robot states another simulator stepped; steps nothing.
    Evaluate(Evaluate),
}

impl Request {
    /// Whether encoded bytes are an `Open`, from their tag (the leading little-endian u32, the
    /// variant's index) alone: a look at a request without decoding it (a `Step` carries every
    /// action).
    pub fn is_open(bytes: &[u8]) -> bool {
        bytes.get(..4) == Some(&[0, 0, 0, 0][..])
    }

    /// The session a request names (none for `Open`).
    pub fn session(&self) -> Option<u64> {
        match self {
            Request::Open(_) => None,
            Request::Step(r) => Some(r.session),
            Request::Reset(r) => Some(r.session),
            Request::Close(r) => Some(r.session),
            Request::Inspect(r) => Some(r.session),
            Request::Evaluate(r) => Some(r.session),
        }
    }
}

/// Open a session.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Open {
    /// Must equal [`PROTOCOL_VERSION`].
    pub protocol_version: u32,
    /// A random number the client picks; later requests must carry it.
    pub client: u64,
    /// Envs in the session.
    pub num_envs: u32,
    /// Env k is seeded `seed + k`.
    pub seed: u64,
    /// TOML merged over the server's task config for this session only (reward-shaping
    /// experiments without a restart); empty for none.
    pub task_overrides: String,
}

/// Step all envs of a session.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Step {
    /// The session.
    pub session: u64,
    /// The client that opened it.
    pub client: u64,
    /// num_envs x action_size values, row-major.
    pub actions: Vec<f32>,
}

/// Reset envs of a session.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Reset {
    /// The session.
    pub session: u64,
    /// The client that opened it.
    pub client: u64,
    /// Env indices to reset; empty resets all.
    pub envs: Vec<u32>,
}

/// Close a session.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Close {
    /// The session.
    pub session: u64,
    /// The client that opened it.
    pub client: u64,
}

/// Describe envs of a session.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Inspect {
    /// The session.
    pub session: u64,
    /// The client that opened it.
    pub client: u64,
    /// Env indices to describe; empty describes all.
    pub envs: Vec<u32>,
}

/// Robot states another simulator stepped under the session's task (a policy played in MuJoCo),
/// to be scored and observed by the task's own code: the observation, reward terms and
/// termination its step would give each state. Arrays are row-major, one row per state; every
/// env's episode stays as it was.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Evaluate {
    /// The session.
    pub session: u64,
    /// The client that opened it.
    pub client: u64,
    /// Per state: the env whose physical parameters (friction, masses, gains) score it.
    pub envs: Vec<u32>,
    /// Per state: its clip, an index into `Opened::clips`.
    pub clip: Vec<u32>,
    /// Per state: the reference frame it is compared with (its episode's start frame, as
    /// `Inspected::frame` gives it after a reset, plus the control steps taken since).
    pub frame: Vec<u32>,
    /// Per state: base x, y, z (m), then the unit quaternion qx, qy, qz, qw; world frame.
    pub base: Vec<f64>,
    /// Per state: base linear (m/s) then angular (rad/s) velocity, world frame.
    pub base_velocity: Vec<f64>,
    /// States x action_size joint positions (rad), the contract's joint order.
    pub q: Vec<f64>,
    /// States x action_size joint velocities (rad/s).
    pub qd: Vec<f64>,
    /// States x action_size: the action that led to each state (zeros at an episode's start).
    pub action: Vec<f32>,
    /// States x action_size: the action before it.
    pub previous_action: Vec<f32>,
}

/// A reply from the server.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Reply {
    /// The session is open.
    Opened(Opened),
    /// One step of every env.
    Stepped(Stepped),
    /// Observations of all envs after a reset.
    Observations(Observations),
    /// The session is closed.
    Closed,
    /// The request failed.
    Error(ErrorReply),
    /// The state of some envs.
    Inspected(Inspected),
    /// Scores and observations of external states.
    Evaluated(Evaluated),
}

/// The task's view of the states of an [`Evaluate`], one row per state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Evaluated {
    /// States x observation_size.
    pub observation: Vec<f32>,
    /// Per state.
    pub reward: Vec<f32>,
    /// States x terms (`Opened::terms`).
    pub terms: Vec<f32>,
    /// Per state: a fall's cause by code, as `Stepped::termination` (0 none).
    pub termination: Vec<u8>,
    /// Per state: its frame's place in the clip's cycle, in [0, 1).
    pub phase: Vec<f32>,
    /// States x action_size: the PD targets a zero action commands at the next control step
    /// (the contract's action offset: the standing pose, or the reference's joint angles one
    /// frame on), rad; the policy's action `a` asks for `offset + action_scale * a`.
    pub offset: Vec<f32>,
    /// Per state: d_C(reference, robot), metres.
    pub d_c: Vec<f32>,
    /// Per state: the mean distance between X*'s matched nodes, metres.
    pub joint_error: Vec<f32>,
    /// Per state: the retargeted reference's base position at its frame: x, y, z.
    pub reference_base: Vec<f32>,
    /// Nodes of the robot's graph in each state, states x nodes x 3 (as `Inspected`).
    pub robot_nodes: Vec<f32>,
    /// Nodes of the person's graph at each state's frame, states x nodes x 3.
    pub reference_nodes: Vec<f32>,
}

/// A new session's facts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Opened {
    /// Its id.
    pub session: u64,
    /// Envs.
    pub num_envs: u32,
    /// Values per observation.
    pub observation_size: u32,
    /// Values per action.
    pub action_size: u32,
    /// Control steps per episode (truncation).
    pub episode_steps: u32,
    /// Seconds per control step.
    pub control_dt: f64,
    /// Reward term names, the column order of `Stepped::terms`.
    pub terms: Vec<String>,
    /// The clips the session imitates, by name; `Stepped::clip` and `Inspected::clip` index it.
    pub clips: Vec<String>,
    /// The session is freed after this many seconds without a request.
    pub lease_s: f64,
    /// Observations of all envs at the start.
    pub observation: Vec<f32>,
}

/// One batched step (see `docs/task.md` for auto-reset semantics).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stepped {
    /// num_envs x observation_size.
    pub observation: Vec<f32>,
    /// num_envs.
    pub reward: Vec<f32>,
    /// num_envs x terms.
    pub terms: Vec<f32>,
    /// num_envs, 0 or 1.
    pub terminated: Vec<u8>,
    /// num_envs, 0 or 1.
    pub truncated: Vec<u8>,
    /// num_envs: why the episode ended early, by code: the task's `Termination` (0 it did not,
    /// 1 pelvis too low, 2 torso tilted too far, 3 lost the reference, 4 non-finite physics;
    /// `kinecorr contract` lists the names by code).
    pub termination: Vec<u8>,
    /// num_envs: the step's place in the clip's cycle, in [0, 1) (before any reset).
    pub phase: Vec<f32>,
    /// num_envs: the step's clip, an index into `Opened::clips` (before any reset).
    pub clip: Vec<u16>,
    /// The envs whose episode ended this step (terminated or truncated), ascending. Last with
    /// `final_observation`, so everything before them has one size per session.
    pub final_envs: Vec<u32>,
    /// final_envs x observation_size: each of those envs' finished episode's last observation
    /// (only theirs: sending a row for every env doubled a step's reply).
    pub final_observation: Vec<f32>,
}

impl Stepped {
    /// The rows of `dense` (num_envs x `width`) for the envs where `done`, and their indices.
    pub fn finals(
        dense: &[f32],
        done: impl Iterator<Item = bool>,
        width: usize,
    ) -> (Vec<u32>, Vec<f32>) {
        let mut envs = Vec::new();
        let mut rows = Vec::new();
        for (k, d) in done.enumerate() {
            if d {
                envs.push(k as u32);
                rows.extend_from_slice(&dense[k * width..(k + 1) * width]);
            }
        }
        (envs, rows)
    }
}

/// Observations of all envs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Observations {
    /// num_envs x observation_size.
    pub observation: Vec<f32>,
}

/// The state of some envs, in world coordinates (metres, Z up), for evaluation and pictures.
/// Arrays are row-major, one row per described env, in the order of `envs`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Inspected {
    /// The described envs.
    pub envs: Vec<u32>,
    /// Control steps into the current episode.
    pub steps: Vec<u32>,
    /// Reference frame of the current step.
    pub frame: Vec<u32>,
    /// Robot base pose: x, y, z, then the unit quaternion qx, qy, qz, qw.
    pub base: Vec<f32>,
    /// Joint angles, envs x action_size, radians.
    pub q: Vec<f32>,
    /// d_C(reference, robot) now, metres.
    pub d_c: Vec<f32>,
    /// The retargeted reference's base position at `frame`: x, y, z.
    pub reference_base: Vec<f32>,
    /// Nodes of the robot's graph, envs x nodes x 3.
    pub robot_nodes: Vec<f32>,
    /// Nodes of the person's graph at `frame`, placed as d_C sees them, envs x nodes x 3.
    pub reference_nodes: Vec<f32>,
    /// The robot graph's edges as node index pairs (flattened; the same in every reply).
    pub robot_edges: Vec<u32>,
    /// The person graph's edges as node index pairs (flattened).
    pub reference_edges: Vec<u32>,
    /// X*: (person node, robot node) pairs, flattened.
    pub pairs: Vec<u32>,
    /// The current clip of each described env, an index into `Opened::clips`.
    pub clip: Vec<u32>,
    /// Robot base velocity: linear (m/s) then angular (rad/s), world frame.
    pub base_velocity: Vec<f32>,
    /// Joint velocities, envs x action_size, rad/s.
    pub qd: Vec<f32>,
}

/// Error codes. Recoverable errors leave the session as it was; fatal ones mean the session (or
/// the request's target) is gone and a new session is needed.
pub mod codes {
    /// Undecodable bytes (recoverable: fix the request).
    pub const MALFORMED: u32 = 1;
    /// Larger than the server's message limit (recoverable).
    pub const TOO_LARGE: u32 = 2;
    /// Another protocol version (fatal for that client).
    pub const VERSION: u32 = 3;
    /// No such session, or its lease expired (fatal: open a new one).
    pub const UNKNOWN_SESSION: u32 = 4;
    /// The session belongs to another client (recoverable for the right client).
    pub const NOT_YOURS: u32 = 5;
    /// Bad actions, indices or options (recoverable).
    pub const BAD_REQUEST: u32 = 6;
    /// Server limits reached: sessions or envs (recoverable later).
    pub const CAPACITY: u32 = 7;
    /// The server failed (fatal for the session).
    pub const INTERNAL: u32 = 8;
}

/// A failed request.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ErrorReply {
    /// One of [`codes`].
    pub code: u32,
    /// Whether the session is unusable after this.
    pub fatal: bool,
    /// What was wrong and what was expected.
    pub message: String,
}

mod decode;
pub use decode::{DecodeError, decode_bounded};

fn config() -> bincode::config::Configuration<
    bincode::config::LittleEndian,
    bincode::config::Fixint,
    bincode::config::NoLimit,
> {
    bincode::config::legacy()
}

/// Encodes a message.
pub fn encode<T: Serialize>(message: &T) -> Vec<u8> {
    bincode::serde::encode_to_vec(message, config()).expect("protocol messages always encode")
}

/// Decodes a message that must use all the bytes, bounded by [`DEFAULT_MAX_MESSAGE_BYTES`]
/// (see [`decode_bounded`] for another limit).
pub fn decode<T: for<'de> Deserialize<'de>>(bytes: &[u8]) -> Result<T, DecodeError> {
    decode_bounded(bytes, DEFAULT_MAX_MESSAGE_BYTES)
}
