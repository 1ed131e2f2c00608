//! Retargeting: per frame, minimise d_C(G1^t, G2(q)) over the robot's floating base and joints
//! within their limits and speeds, with the analytic gradient and a warm start from the previous
//! frame; with the clip's foot contacts (`crate::contact`), the planted feet held on the ground.
//!
//! The optimiser is projected gradient descent with Barzilai-Borwein steps and a backtracking
//! safeguard (spectral projected gradient): it needs only the gradient, handles the joint boxes by
//! clamping, and converges in a few dozen steps from a warm start.

use kinecorr_config::ConfigError;
use kinecorr_correspondence::{Configuration, ForwardKinematics, PoseMetric};
use nalgebra::{Isometry3, UnitQuaternion, Vector2, Vector3};
use serde::{Deserialize, Serialize};

use crate::calibration::Calibration;
use crate::contact::{ContactWeights, FootContacts};
use crate::error::Result;
use crate::motion::Motion;
use crate::trajectory::Trajectory;

/// Retargeting settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RetargetConfig {
    /// Optimiser steps per frame at most. Default 200.
    pub max_iterations: usize,
    /// Stop when a step lowers the objective by less than this (metres). Default 1e-7.
    pub tolerance: f64,
    /// Weight (m / rad^2) of the squared change of joint angles since the previous frame. Default 0.01.
    pub smoothness: f64,
    /// Weight (m / rad^2) of the squared distance of joint angles from the robot's rest pose. Default 0.001.
    pub rest_weight: f64,
    /// Weight (m) of the base's tilt, |horizontal part of its up axis|^2 (sin^2 of the tilt).
    /// A robot base that leans with the person's chest (H1's torso turns only about yaw) puts
    /// the centre of mass ahead of the feet; this keeps the reference balanced. Default 1 (as shipped).
    pub upright_weight: f64,
    /// With foot contacts ([`Retargeter::with_contacts`], `crate::contact`): weight (1/m) of
    /// the squared height of a planted foot's lowest point above or below the ground, and of a
    /// foot in the air below it. Default 500 (1 cm costs 0.05). 0 turns contacts off.
    pub ground_weight: f64,
    /// Weight of a planted foot's sole tilt (|horizontal part of its normal|^2, sin^2 of the
    /// tilt). Default 1.
    pub level_weight: f64,
    /// Weight (1/m) of the squared horizontal distance of a planted foot from where it touched
    /// down. Default 300.
    pub plant_weight: f64,
}

impl Default for RetargetConfig {
    fn default() -> Self {
        Self {
            max_iterations: 200,
            tolerance: 1e-7,
            smoothness: 0.01,
            rest_weight: 0.001,
            upright_weight: 1.0,
            ground_weight: 500.0,
            level_weight: 1.0,
            plant_weight: 300.0,
        }
    }
}

impl RetargetConfig {
    /// Checks ranges; the message names the key.
    pub fn validate(&self) -> std::result::Result<(), ConfigError> {
        if self.max_iterations == 0 {
            return Err(ConfigError::key(
                "retarget.max_iterations",
                "0: expected at least 1",
            ));
        }
        for (key, v) in [
            ("retarget.tolerance", self.tolerance),
            ("retarget.smoothness", self.smoothness),
            ("retarget.rest_weight", self.rest_weight),
            ("retarget.upright_weight", self.upright_weight),
            ("retarget.ground_weight", self.ground_weight),
            ("retarget.level_weight", self.level_weight),
            ("retarget.plant_weight", self.plant_weight),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ConfigError::key(
                    key,
                    format!("{v}: expected a finite value >= 0"),
                ));
            }
        }
        Ok(())
    }
}

/// One retargeted frame.
#[derive(Clone, Debug)]
pub struct RetargetedFrame {
    /// The robot configuration.
    pub config: Configuration,
    /// d_C at the solution (metres, including the rotation term).
    pub d_c: f64,
    /// Mean distance between matched node positions, centimetres.
    pub residual_cm: f64,
    /// Optimiser steps taken.
    pub iterations: usize,
}

/// Retargets frames of a calibrated person to the robot, keeping its buffers between frames.
pub struct Retargeter<'a> {
    calibration: &'a Calibration,
    config: RetargetConfig,
    metric: PoseMetric,
    human_fk: ForwardKinematics,
    robot_fk: ForwardKinematics,
    expert: Vec<Isometry3<f64>>,
    grad: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// Each joint's speed limit (rad/s or m/s; infinite where the description gives none) and
    /// the box of the frame being solved: its range, narrowed to what the limit lets it move
    /// from the previous frame in one frame time (`run`'s rate).
    speed: Vec<f64>,
    frame_lower: Vec<f64>,
    frame_upper: Vec<f64>,
    frame_dt: Option<f64>,
    previous: Option<Configuration>,
    /// The clip's foot contacts, the frame being solved, and where each planted foot touched
    /// down (None in the air, and on its touchdown frame).
    contacts: Option<FootContacts>,
    frame_index: usize,
    anchors: [Option<Vector2<f64>>; 2],
    contact_grad: Vec<f64>,
}

impl<'a> Retargeter<'a> {
    /// A retargeter for a calibration.
    pub fn new(calibration: &'a Calibration, config: RetargetConfig) -> Result<Self> {
        config.validate()?;
        let robot = calibration.robot.model();
        let mut lower = vec![f64::NEG_INFINITY; robot.nq()];
        let mut upper = vec![f64::INFINITY; robot.nq()];
        let mut speed = vec![f64::INFINITY; robot.nq()];
        for j in robot.joints() {
            if let Some(l) = j.limits {
                for k in 0..j.kind.dof() {
                    lower[j.q_offset + k] = l.lower;
                    upper[j.q_offset + k] = l.upper;
                    if l.velocity > 0.0 {
                        speed[j.q_offset + k] = l.velocity;
                    }
                }
            }
        }
        Ok(Self {
            calibration,
            config,
            metric: calibration.config.distance,
            human_fk: ForwardKinematics::new(calibration.human.model()),
            robot_fk: ForwardKinematics::new(robot),
            expert: Vec::new(),
            grad: vec![0.0; 6 + robot.nq()],
            frame_lower: lower.clone(),
            frame_upper: upper.clone(),
            lower,
            upper,
            speed,
            frame_dt: None,
            previous: None,
            contacts: None,
            frame_index: 0,
            anchors: [None, None],
            contact_grad: vec![0.0; 6 + robot.nq()],
        })
    }

    /// Retargets with the clip's foot contacts (`crate::contact`) as terms of each frame's
    /// objective, under the `ground_weight`, `level_weight` and `plant_weight` keys: `run`'s
    /// frames must be the ones `contacts` was made for (its rate and duration).
    pub fn with_contacts(mut self, contacts: FootContacts) -> Self {
        self.contacts = Some(contacts);
        self
    }

    /// Objective and gradient at `c` (into `self.grad`).
    fn evaluate(&mut self, c: &Configuration) -> f64 {
        let cal = self.calibration;
        let mut f = cal.correspondence().divergence_and_gradient(
            &self.metric,
            &self.expert,
            &cal.robot,
            c,
            &mut self.robot_fk,
            &mut self.grad,
        );
        if self.config.upright_weight > 0.0 {
            // f = w (u_x^2 + u_y^2) with u the base's up axis; a world-frame rotation w moves u
            // by w x u, so df/dw = 2 w (u x P u), P dropping z.
            let u = c.base.rotation * Vector3::z();
            let pu = Vector3::new(u.x, u.y, 0.0);
            f += self.config.upright_weight * pu.norm_squared();
            let g = u.cross(&pu) * (2.0 * self.config.upright_weight);
            for k in 0..3 {
                self.grad[3 + k] += g[k];
            }
        }
        if let Some(contacts) = &self.contacts
            && self.config.ground_weight > 0.0
        {
            let w = ContactWeights {
                ground: self.config.ground_weight,
                level: self.config.level_weight,
                plant: self.config.plant_weight,
            };
            // `robot_fk` holds the link poses at `c` from d_C's pass above.
            f += contacts.cost_and_gradient(
                &mut self.robot_fk,
                cal.robot.model(),
                c,
                self.frame_index,
                &self.anchors,
                w,
                (&mut self.grad, &mut self.contact_grad),
            );
        }
        let rest = &cal.robot_rest.q;
        for k in 0..c.q.len() {
            let dr = c.q[k] - rest[k];
            f += self.config.rest_weight * dr * dr;
            self.grad[6 + k] += 2.0 * self.config.rest_weight * dr;
            if let Some(p) = &self.previous {
                let ds = c.q[k] - p.q[k];
                f += self.config.smoothness * ds * ds;
                self.grad[6 + k] += 2.0 * self.config.smoothness * ds;
            }
        }
        f
    }

    /// `c` moved by `-step * direction` in the tangent space, joints clamped to their limits.
    fn step(&self, c: &Configuration, direction: &[f64], step: f64) -> Configuration {
        let mut out = c.clone();
        out.base.translation.vector -=
            Vector3::new(direction[0], direction[1], direction[2]) * step;
        let w = Vector3::new(direction[3], direction[4], direction[5]) * -step;
        // The gradient's angular part is about the base origin in the world frame.
        out.base.rotation = UnitQuaternion::from_scaled_axis(w) * out.base.rotation;
        for k in 0..out.q.len() {
            out.q[k] = (out.q[k] - step * direction[6 + k])
                .clamp(self.frame_lower[k], self.frame_upper[k]);
        }
        out
    }

    /// Tangent difference b - a: [dp, dw, dq].
    fn difference(a: &Configuration, b: &Configuration, out: &mut Vec<f64>) {
        out.clear();
        out.extend((b.base.translation.vector - a.base.translation.vector).iter());
        out.extend(
            (b.base.rotation * a.base.rotation.inverse())
                .scaled_axis()
                .iter(),
        );
        out.extend(b.q.iter().zip(&a.q).map(|(x, y)| x - y));
    }

    /// Retargets one person configuration, warm-started from the previous frame (or from the
    /// robot's rest pose under the person's root for the first frame).
    pub fn frame(&mut self, person: &Configuration) -> RetargetedFrame {
        let cal = self.calibration;
        cal.expert_poses(person, &mut self.human_fk, &mut self.expert);
        // Joint speeds held: within `run`, no joint moves farther from the previous frame than
        // its limit allows in one frame time (the warm start lies inside that box).
        for k in 0..self.lower.len() {
            let reach = match (&self.previous, self.frame_dt) {
                // A hair inside the limit, so that rounding never reads as past it.
                (Some(p), Some(dt)) => Some((p.q[k], self.speed[k] * dt * (1.0 - 1e-9))),
                _ => None,
            };
            (self.frame_lower[k], self.frame_upper[k]) = match reach {
                Some((q, d)) if d.is_finite() => (
                    self.lower[k].max(q - d).min(q),
                    self.upper[k].min(q + d).max(q),
                ),
                _ => (self.lower[k], self.upper[k]),
            };
        }
        let mut x = match &self.previous {
            Some(p) => p.clone(),
            None => {
                let mut c = cal.robot_rest.clone();
                let root = self.expert[0].translation.vector;
                c.base.translation.vector.x = root.x;
                c.base.translation.vector.y = root.y;
                c
            }
        };
        let mut f = self.evaluate(&x);
        let mut g = self.grad.clone();
        let mut alpha = 0.05;
        let (mut s, mut y) = (Vec::new(), Vec::new());
        let mut iterations = 0;
        for _ in 0..self.config.max_iterations {
            iterations += 1;
            let mut accepted = None;
            let mut a = alpha;
            for _ in 0..30 {
                let candidate = self.step(&x, &g, a);
                let fc = self.evaluate(&candidate);
                if fc < f {
                    accepted = Some((candidate, fc));
                    break;
                }
                a *= 0.5;
            }
            let Some((next, f_next)) = accepted else {
                break;
            };
            let gain = f - f_next;
            Self::difference(&x, &next, &mut s);
            y.clear();
            y.extend(self.grad.iter().zip(&g).map(|(a, b)| a - b));
            let sy: f64 = s.iter().zip(&y).map(|(a, b)| a * b).sum();
            let ss: f64 = s.iter().map(|a| a * a).sum();
            alpha = if sy > 1e-18 {
                (ss / sy).clamp(1e-5, 1.0)
            } else {
                (a * 2.0).min(1.0)
            };
            x = next;
            f = f_next;
            g.copy_from_slice(&self.grad);
            if gain < self.config.tolerance {
                break;
            }
        }
        let d_c = cal.correspondence().divergence_and_gradient(
            &self.metric,
            &self.expert,
            &cal.robot,
            &x,
            &mut self.robot_fk,
            &mut self.grad,
        );
        let residual_cm = self.residual_cm(&x);
        self.previous = Some(x.clone());
        RetargetedFrame {
            config: x,
            d_c,
            residual_cm,
            iterations,
        }
    }

    /// Mean matched-node position error (cm) of the robot at `c` against the current expert frame.
    fn residual_cm(&mut self, c: &Configuration) -> f64 {
        let cal = self.calibration;
        self.robot_fk.update(cal.robot.model(), c);
        let links = cal.robot.node_links();
        let pairs = &cal.correspondence().pairs;
        let total: f64 = pairs
            .iter()
            .map(|&(i, a)| {
                (self.robot_fk.link_poses[links[a]].translation.vector
                    - self.expert[i].translation.vector)
                    .norm()
            })
            .sum();
        100.0 * total / pairs.len().max(1) as f64
    }

    /// Retargets `motion` sampled at `rate` Hz for `duration` seconds into a trajectory.
    pub fn run(&mut self, motion: &Motion, rate: f64, duration: f64) -> Result<Trajectory> {
        let frames = motion.resample(rate, duration)?;
        let robot = self.calibration.robot.model();
        let mut t = Trajectory::new(robot, rate, &motion.name);
        // Contacts with no frames (a person whose feet the body plan does not find) only keep
        // the robot's feet out of the ground.
        if let Some(c) = &self.contacts
            && !c.is_empty()
            && c.len() < frames.len()
        {
            return Err(crate::error::Error::Invalid {
                what: "foot contacts".into(),
                message: format!(
                    "they cover {} frames, the clip at {rate} Hz for {duration} s has {}: expected contacts made for the same rate and duration",
                    c.len(),
                    frames.len()
                ),
            });
        }
        self.previous = None;
        self.anchors = [None, None];
        self.frame_dt = Some(1.0 / rate);
        for (k, person) in frames.iter().enumerate() {
            self.frame_index = k;
            let r = self.frame(person);
            self.touch_down(k, &r.config);
            t.push(&r.config, r.residual_cm);
        }
        Ok(t)
    }

    /// After frame `k` is solved at `c`: a foot planted from this frame on is anchored where it
    /// stands; a foot that lifts lets go.
    fn touch_down(&mut self, k: usize, c: &Configuration) {
        let Some(contacts) = &self.contacts else {
            return;
        };
        let at = contacts.anchors(&mut self.robot_fk, self.calibration.robot.model(), c);
        for side in 0..2 {
            if !contacts.planted(side, k) {
                self.anchors[side] = None;
            } else if self.anchors[side].is_none() {
                self.anchors[side] = at[side];
            }
        }
    }
}
