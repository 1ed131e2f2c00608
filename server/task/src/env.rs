//! One imitation environment: a robot world following the reference from a random phase.

use std::sync::Arc;

use kinecorr_correspondence::{ForwardKinematics, KinematicModel};
use kinecorr_sim::{RobotState, RobotWorld};
use nalgebra::{Isometry3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

use crate::config::{ActionOffset, TaskConfig};
use crate::error::Result;
use crate::reference::Reference;
use crate::reward::{self, StepView, TERM_COUNT};

mod external;
mod observation;
pub use external::{Evaluation, ExternalState};
pub use observation::{OBSERVATION, ObservationDims, ObservationTerm, observation_size};

/// Per-env physical parameters, drawn at reset (domain randomisation) or set by the caller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnvParams {
    /// Ground friction coefficient.
    pub friction: f64,
    /// Multiplies every link's mass and inertia.
    pub mass_scale: f64,
    /// Multiplies every PD gain.
    pub gain_scale: f64,
}

/// A clip a batch imitates.
pub struct Clip {
    /// Its name in the library.
    pub name: String,
    /// Its sampling weight (relative).
    pub weight: f64,
    /// Its reference (shared by every session with the same reference key).
    pub reference: Arc<Reference>,
}

/// What the batch shares between its envs (read-only).
pub struct Shared {
    /// The task settings.
    pub config: TaskConfig,
    /// The imitated clips (at least one); all share one calibration, so one X*.
    pub clips: Vec<Clip>,
    /// The robot's kinematic model.
    pub model: KinematicModel,
    /// The robot's URDF (inertials, collisions).
    pub urdf: urdf_rs::Robot,
    /// Standing joint angles (the action's zero).
    pub standing: Vec<f64>,
    /// Expert nodes that X* matches, in pair order.
    pub matched_expert: Vec<usize>,
    /// `reward.weights` resolved once.
    pub weights: reward::Weights,
}

impl Shared {
    /// The calibration every clip shares (X*, the graphs).
    pub fn calibration(&self) -> &kinecorr_motion::Calibration {
        &self.clips[0].reference.calibration
    }

    /// A clip drawn by weight (no draw, so no change to the random stream, for one clip).
    fn draw_clip(&self, rng: &mut Pcg64) -> usize {
        if self.clips.len() == 1 {
            return 0;
        }
        let total: f64 = self.clips.iter().map(|c| c.weight).sum();
        let mut x = rng.random_range(0.0..total);
        for (k, c) in self.clips.iter().enumerate() {
            if x < c.weight {
                return k;
            }
            x -= c.weight;
        }
        self.clips.len() - 1
    }
}

/// Why an episode ended early (the wire carries it as the discriminant).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[repr(u8)]
pub enum Termination {
    /// It did not.
    #[default]
    None = 0,
    /// The pelvis fell below `termination.min_base_height`.
    Height = 1,
    /// The torso tilted past `termination.max_tilt`.
    Tilt = 2,
    /// d_C passed `termination.max_d_c` (the robot lost the reference).
    Tracking = 3,
    /// The physics state went non-finite.
    Physics = 4,
}

impl Termination {
    /// Every cause, by code (its discriminant is its index): the one table of them; the
    /// deployment contract carries the names, and the Python client is tested against it.
    pub const ALL: [Termination; 5] = [
        Termination::None,
        Termination::Height,
        Termination::Tilt,
        Termination::Tracking,
        Termination::Physics,
    ];

    /// Its name, as logs, the contract and the client call it.
    pub fn name(self) -> &'static str {
        match self {
            Termination::None => "none",
            Termination::Height => "height",
            Termination::Tilt => "tilt",
            Termination::Tracking => "tracking",
            Termination::Physics => "physics",
        }
    }
}

/// What the fall checks read of a step.
struct FallView<'a> {
    /// The root's height, m.
    height: f64,
    /// The root's up axis from the world's, rad.
    tilt: f64,
    /// d_C against the reference, m.
    d_c: f64,
    limits: &'a crate::config::TerminationConfig,
}

/// Whether a step is a fall of one cause.
type FallCheck = fn(&FallView) -> bool;

/// The falls in the order they are checked: the first that holds ends the episode (non-finite
/// physics is checked before them all, since nothing else can be read then). A new cause is a
/// `Termination` variant, its name, and a row here.
const FALLS: [(Termination, FallCheck); 3] = [
    (Termination::Height, |v| v.height < v.limits.min_base_height),
    (Termination::Tilt, |v| v.tilt > v.limits.max_tilt),
    (Termination::Tracking, |v| {
        v.limits.max_d_c.is_some_and(|m| v.d_c > m)
    }),
];

/// Outcome of one env step.
#[derive(Clone, Debug, PartialEq)]
pub struct StepResult {
    /// Weighted sum of the terms.
    pub reward: f64,
    /// Each term's unweighted value, in [`reward::TERMS`] order.
    pub terms: [f64; TERM_COUNT],
    /// The episode reached its length.
    pub truncated: bool,
    /// Why the episode ended early (fall, lost reference, non-finite physics), if it did: the
    /// first that applies, in the enum's order.
    pub termination: Termination,
    /// Where in the clip's cycle this step's reference frame lies, in [0, 1).
    pub phase: f64,
    /// The step's clip (its position in the batch's clips).
    pub clip: usize,
}

/// An env's state for evaluation and pictures, world coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// Control steps into the episode.
    pub steps: usize,
    /// The current clip (its position in the batch's clips).
    pub clip: usize,
    /// Reference frame of the current step.
    pub frame: usize,
    /// Robot base pose.
    pub base: Isometry3<f64>,
    /// Joint angles.
    pub q: Vec<f64>,
    /// Base linear velocity, world frame (m/s).
    pub base_linear_velocity: Vector3<f64>,
    /// Base angular velocity, world frame (rad/s).
    pub base_angular_velocity: Vector3<f64>,
    /// Joint velocities (rad/s).
    pub joint_velocities: Vec<f64>,
    /// d_C(reference, robot), metres.
    pub d_c: f64,
    /// The retargeted reference's base position at `frame`.
    pub reference_base: Vector3<f64>,
    /// The robot graph's node positions.
    pub robot_nodes: Vec<Vector3<f64>>,
    /// The person graph's node positions at `frame`, placed as d_C sees them.
    pub reference_nodes: Vec<Vector3<f64>>,
}

/// The PD targets a zero action asks for at reference frame `frame` of clip `clip`: the
/// standing pose, or the reference's joint angles there (`action_offset`).
fn zero_action_targets(shared: &Shared, clip: usize, frame: usize) -> &[f64] {
    let reference = &shared.clips[clip].reference;
    match shared.config.action_offset {
        ActionOffset::Standing => &shared.standing,
        ActionOffset::Reference => &reference.robot[frame.min(reference.robot.len() - 1)].q,
    }
}

/// One environment.
pub struct Env {
    shared: Arc<Shared>,
    world: RobotWorld,
    rng: Pcg64,
    /// The current clip (position in `shared.clips`).
    clip: usize,
    /// Reference frame of the current step.
    frame: usize,
    steps: usize,
    last_action: Vec<f32>,
    targets: Vec<f64>,
    state: RobotState,
    fk: ForwardKinematics,
    poses: Vec<Isometry3<f64>>,
    torques: Vec<f64>,
    limits: Vec<(f64, f64)>,
    params: EnvParams,
    /// The clip and frame every episode starts at, where the config fixes them
    /// (`reset_phase = "spread"`).
    start_frame: Option<(usize, usize)>,
}

impl Env {
    /// An env seeded with `seed`, reset once; `start_frame` (clip, frame) fixes where its
    /// episodes start (otherwise a clip by weight and a random phase each time).
    pub fn new(
        shared: Arc<Shared>,
        seed: u64,
        start_frame: Option<(usize, usize)>,
    ) -> Result<Self> {
        let mut rng = Pcg64::seed_from_u64(seed);
        let params = Self::draw_params(&shared, &mut rng);
        let (world, clip, frame) = Self::start(&shared, &mut rng, &params, start_frame)?;
        let state = world.state();
        let nq = shared.model.nq();
        let limits = world.joint_limits();
        let fk = ForwardKinematics::new(&shared.model);
        let targets = state.config.q.clone();
        Ok(Self {
            world,
            rng,
            clip,
            frame,
            steps: 0,
            last_action: vec![0.0; nq],
            targets,
            state,
            fk,
            poses: Vec::new(),
            torques: vec![0.0; nq],
            limits,
            params,
            start_frame,
            shared,
        })
    }

    fn draw_params(shared: &Shared, rng: &mut Pcg64) -> EnvParams {
        let r = &shared.config.randomization;
        let mut draw = |[lo, hi]: [f64; 2]| {
            if lo < hi {
                rng.random_range(lo..hi)
            } else {
                lo
            }
        };
        EnvParams {
            friction: draw(r.friction),
            mass_scale: draw(r.mass_scale),
            gain_scale: draw(r.gain_scale),
        }
    }

    /// A fresh world at (clip, frame) `at`, or a clip by weight at a random phase (reference
    /// state initialisation), moving with the reference when `reset_with_velocity`.
    fn start(
        shared: &Shared,
        rng: &mut Pcg64,
        params: &EnvParams,
        at: Option<(usize, usize)>,
    ) -> Result<(RobotWorld, usize, usize)> {
        let cfg = &shared.config;
        let clip = match at {
            Some((c, _)) if c < shared.clips.len() => c,
            Some((c, _)) => {
                return Err(crate::error::argument(
                    "reset clip",
                    format!(
                        "{c}: expected below {} (the batch's clips)",
                        shared.clips.len()
                    ),
                ));
            }
            None => shared.draw_clip(rng),
        };
        let reference = &shared.clips[clip].reference;
        let frame = match at {
            Some((_, f)) if f < reference.cycle_steps => f,
            Some((_, f)) => {
                return Err(crate::error::argument(
                    "reset frame",
                    format!(
                        "{f}: expected below {} (one cycle of clip {:?})",
                        reference.cycle_steps, shared.clips[clip].name
                    ),
                ));
            }
            None => rng.random_range(0..reference.cycle_steps),
        };
        let mut init = reference.robot[frame].clone();
        for q in init.q.iter_mut() {
            if cfg.reset_joint_noise > 0.0 {
                *q += rng.random_range(-cfg.reset_joint_noise..cfg.reset_joint_noise);
            }
        }
        let mut physics = cfg.physics.clone();
        physics.friction = params.friction;
        physics.mass_scale = params.mass_scale;
        for g in physics.gains.values_mut() {
            g.kp *= params.gain_scale;
            g.kd *= params.gain_scale;
        }
        let mut world = RobotWorld::new(&shared.model, &shared.urdf, &physics, &init)?;
        if cfg.reset_with_velocity {
            let v = &reference.velocity[frame];
            world.set_velocities(&v.linear, &v.angular, &v.joints);
        }
        Ok((world, clip, frame))
    }

    /// Starts a new episode; `params` overrides the randomised physical parameters and `at`
    /// the start (clip, frame) (the env's fixed start, else a clip by weight at a random phase).
    pub fn reset(&mut self, params: Option<EnvParams>, at: Option<(usize, usize)>) -> Result<()> {
        self.params = params.unwrap_or_else(|| Self::draw_params(&self.shared, &mut self.rng));
        let at = at.or(self.start_frame);
        let (world, clip, frame) = Self::start(&self.shared, &mut self.rng, &self.params, at)?;
        self.world = world;
        self.clip = clip;
        self.frame = frame;
        self.steps = 0;
        self.last_action.iter_mut().for_each(|a| *a = 0.0);
        self.state = self.world.state();
        self.targets.clone_from(&self.state.config.q);
        Ok(())
    }

    /// Shoves the robot: adds `dv` (m/s, world frame) to its base velocity before the next step.
    pub fn push(&mut self, dv: &Vector3<f64>) {
        self.world.push(dv);
        self.state = self.world.state();
    }

    /// The parameters of the current episode.
    pub fn params(&self) -> EnvParams {
        self.params
    }
    /// The robot's current state.
    pub fn state(&self) -> &RobotState {
        &self.state
    }
    /// Reference frame index of the current step.
    pub fn frame(&self) -> usize {
        self.frame
    }
    /// The current clip (its position in the batch's clips).
    pub fn clip(&self) -> usize {
        self.clip
    }

    fn reference(&self) -> &Reference {
        &self.shared.clips[self.clip].reference
    }

    /// The robot and the reference now.
    pub fn snapshot(&mut self) -> Snapshot {
        let d_c = self.d_c();
        let reference = self.reference();
        Snapshot {
            steps: self.steps,
            clip: self.clip,
            frame: self.frame,
            base: self.state.config.base,
            q: self.state.config.q.clone(),
            base_linear_velocity: self.state.base_linear_velocity,
            base_angular_velocity: self.state.base_angular_velocity,
            joint_velocities: self.state.joint_velocities.clone(),
            d_c,
            reference_base: reference.robot[self.frame].base.translation.vector,
            robot_nodes: self.poses.iter().map(|p| p.translation.vector).collect(),
            reference_nodes: reference.expert[self.frame]
                .iter()
                .map(|p| p.translation.vector)
                .collect(),
        }
    }

    /// d_C between the robot's current state and the reference frame `frame`.
    fn d_c(&mut self) -> f64 {
        let reference = &self.shared.clips[self.clip].reference;
        let cal = &reference.calibration;
        self.fk.update(&self.shared.model, &self.state.config);
        cal.robot.node_poses(&self.fk, &mut self.poses);
        cal.correspondence().divergence(
            &cal.config.distance,
            &reference.expert[self.frame],
            &self.poses,
        )
    }

    /// Where the current reference frame lies in the clip's cycle, in [0, 1).
    fn phase(&self) -> f64 {
        let cycle = self.reference().cycle_steps;
        (self.frame % cycle) as f64 / cycle as f64
    }

    /// One control step with an already validated, finite action. Does not reset; the batch does.
    pub fn step(&mut self, action: &[f32]) -> StepResult {
        let clip = self.clip;
        self.set_targets(action, self.frame + 1);
        self.world.set_targets(&self.targets);
        let stepped = self.world.step();
        self.frame += 1;
        self.steps += 1;
        if stepped {
            self.state = self.world.state();
        }
        let s = &self.state;
        let finite = stepped
            && s.config
                .q
                .iter()
                .chain(&s.joint_velocities)
                .all(|v| v.is_finite())
            && s.config
                .base
                .translation
                .vector
                .iter()
                .all(|v| v.is_finite())
            && s.base_linear_velocity
                .iter()
                .chain(s.base_angular_velocity.iter())
                .all(|v| v.is_finite());
        let phase = self.phase();
        if !finite {
            return StepResult {
                reward: 0.0,
                terms: [0.0; TERM_COUNT],
                truncated: false,
                termination: Termination::Physics,
                phase,
                clip,
            };
        }
        self.score(action, phase).0
    }

    /// The PD targets of `action` at reference frame `frame` (the step's, after it advances).
    fn set_targets(&mut self, action: &[f32], frame: usize) {
        let offset = zero_action_targets(&self.shared, self.clip, frame);
        for (k, t) in self.targets.iter_mut().enumerate() {
            *t = offset[k] + self.shared.config.action_scale * action[k] as f64;
        }
    }

    /// The reward terms, the termination and the truncation of the state reached by `action`
    /// (finite), against the current frame, and its d_C; `action` becomes the last action.
    fn score(&mut self, action: &[f32], phase: f64) -> (StepResult, f64) {
        let shared = self.shared.clone();
        let cfg = &shared.config;
        let reference = &shared.clips[self.clip].reference;
        let d_c = self.d_c();
        self.world
            .pd_torques(&self.targets, &self.state, &mut self.torques);
        let mut terms = [0.0; TERM_COUNT];
        let step = StepView {
            d_c,
            sigma: cfg.reward.sigma,
            action,
            previous_action: &self.last_action,
            torques: &self.torques,
            q: &self.state.config.q,
            limits: &self.limits,
        };
        let reward = shared.weights.evaluate(&step, &mut terms);
        self.last_action.copy_from_slice(action);
        let base = &self.state.config.base;
        let up = base.rotation * Vector3::z();
        let tilt = up.z.clamp(-1.0, 1.0).acos();
        let view = FallView {
            height: base.translation.vector.z,
            tilt,
            d_c,
            limits: &cfg.termination,
        };
        let termination = FALLS
            .iter()
            .find(|(_, fell)| fell(&view))
            .map_or(Termination::None, |(t, _)| *t);
        // A clip that does not loop ends its episodes where it ends.
        let clip_over = !reference.looping && self.frame >= reference.cycle_steps;
        let truncated =
            termination == Termination::None && (self.steps >= cfg.episode_steps() || clip_over);
        let result = StepResult {
            reward,
            terms,
            truncated,
            termination,
            phase,
            clip: self.clip,
        };
        (result, d_c)
    }

    /// Writes the observation: the terms of [`OBSERVATION`] in order.
    pub fn observe(&self, out: &mut [f32]) {
        let mut k = 0;
        let mut put = |v: f64| {
            out[k] = v as f32;
            k += 1;
        };
        for term in OBSERVATION {
            (term.write)(self, &mut put);
        }
        debug_assert_eq!(k, out.len(), "the terms wrote the observation's size");
    }
}
