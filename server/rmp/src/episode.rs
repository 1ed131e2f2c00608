//! Plays a leader trajectory through a follower (or the IK baseline) and measures what matters:
//! d_C, the tool's tracking error, joint-limit margins, obstacle and self-collision distances
//! (of the RMPs' spheres; the sim crate measures the URDF's shapes).

use nalgebra::{Isometry3, Point3};
use serde::Serialize;

use crate::follower::Follower;
use crate::geometry::LinkSphere;
use crate::maps::ArmKinematics;

/// Per-step figures of one episode.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Trace {
    /// d_C per step, m.
    pub d_c: Vec<f64>,
    /// Distance of the follower's tool node from the leader's matched node per step, m.
    pub tool_error: Vec<f64>,
    /// Smallest distance of any joint to a position limit per step, rad (negative: beyond).
    pub joint_margin: Vec<f64>,
    /// Smallest |speed| / limit margin per step: 1 - max |qd| / vmax.
    pub speed_margin: Vec<f64>,
    /// Smallest sphere-to-obstacle distance per step, m (infinite with no obstacle).
    pub obstacle_distance: Vec<f64>,
    /// Smallest gap between watched sphere pairs per step, m.
    pub self_distance: Vec<f64>,
    /// Follower joint positions per step.
    pub q: Vec<Vec<f64>>,
    /// Steps where the integrator had to clamp.
    pub clamped: usize,
}

/// Summary of a trace.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// Mean d_C, m.
    pub d_c_mean: f64,
    /// Mean and max tool error, m.
    pub tool_error_mean: f64,
    /// Max tool error, m.
    pub tool_error_max: f64,
    /// Smallest joint margin, rad.
    pub joint_margin_min: f64,
    /// Smallest speed margin (fraction of the limit).
    pub speed_margin_min: f64,
    /// Smallest obstacle distance, m.
    pub obstacle_distance_min: f64,
    /// Smallest self-collision gap, m.
    pub self_distance_min: f64,
    /// Integrator clamps.
    pub clamped: usize,
}

impl Trace {
    /// Means, maxima and minima.
    pub fn summary(&self) -> Summary {
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
        let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
        Summary {
            d_c_mean: mean(&self.d_c),
            tool_error_mean: mean(&self.tool_error),
            tool_error_max: self.tool_error.iter().copied().fold(0.0, f64::max),
            joint_margin_min: min(&self.joint_margin),
            speed_margin_min: min(&self.speed_margin),
            obstacle_distance_min: min(&self.obstacle_distance),
            self_distance_min: min(&self.self_distance),
            clamped: self.clamped,
        }
    }
}

/// Geometry to measure a follower configuration against.
pub struct Meter {
    arm: ArmKinematics,
    spheres: Vec<LinkSphere>,
    pairs: Vec<(usize, usize)>,
    obstacles: Vec<crate::geometry::Obstacle>,
    limits: Vec<(f64, f64, f64)>,
    tool_link: usize,
    leader_tool_node: usize,
}

impl Meter {
    /// Measures like `follower`'s RMPs see it: its spheres, obstacles, limits, the tool pair of X*.
    pub fn new(follower: &Follower, obstacles: &[crate::geometry::Obstacle], skip: usize) -> Self {
        let model = follower.calibration.follower.model().clone();
        let spheres = follower.spheres.clone();
        let mut pairs = Vec::new();
        for a in 0..spheres.len() {
            for b in a + 1..spheres.len() {
                if !crate::follower::neighbours(&model, spheres[a].link, spheres[b].link, skip) {
                    pairs.push((a, b));
                }
            }
        }
        let (leader_tool_node, tool_link) = follower.tool;
        Self {
            arm: ArmKinematics::new(model, Isometry3::identity()),
            spheres,
            pairs,
            obstacles: obstacles.to_vec(),
            limits: follower.limits.clone(),
            tool_link,
            leader_tool_node,
        }
    }

    /// Records the follower state (q, qd) against the leader's node poses.
    pub fn record(&mut self, trace: &mut Trace, q: &[f64], qd: &[f64], expert: &[Isometry3<f64>]) {
        let poses = self.arm.update(q).to_vec();
        let centre = |s: &LinkSphere| (poses[s.link] * Point3::from(s.center)).coords;
        let tool = poses[self.tool_link].translation.vector;
        trace
            .tool_error
            .push((tool - expert[self.leader_tool_node].translation.vector).norm());
        trace.joint_margin.push(
            q.iter()
                .zip(&self.limits)
                .map(|(q, (lo, hi, _))| (q - lo).min(hi - q))
                .fold(f64::INFINITY, f64::min),
        );
        trace.speed_margin.push(
            qd.iter()
                .zip(&self.limits)
                .map(|(v, (_, _, vmax))| 1.0 - v.abs() / vmax)
                .fold(f64::INFINITY, f64::min),
        );
        let mut od = f64::INFINITY;
        for s in &self.spheres {
            for o in &self.obstacles {
                od = od.min(o.distance(&centre(s)).0 - s.radius);
            }
        }
        trace.obstacle_distance.push(od);
        let mut sd = f64::INFINITY;
        for &(a, b) in &self.pairs {
            let (sa, sb) = (&self.spheres[a], &self.spheres[b]);
            sd = sd.min((centre(sa) - centre(sb)).norm() - sa.radius - sb.radius);
        }
        trace.self_distance.push(sd);
        trace.q.push(q.to_vec());
    }
}

/// Plays `leader` (one joint vector per control step) through `follower`.
pub fn run_follower(follower: &mut Follower, leader: &[Vec<f64>], meter: &mut Meter) -> Trace {
    let mut trace = Trace::default();
    for q in leader {
        follower.set_leader(Some(q)).expect("scripted leader fits");
        let r = follower.step();
        trace.d_c.push(r.d_c);
        trace.clamped += usize::from(r.clamped > 0);
        let (q, qd) = (follower.q.clone(), follower.qd.clone());
        meter.record(&mut trace, &q, &qd, follower.expert_poses());
    }
    trace
}

/// Plays `leader` through the damped-least-squares IK baseline ([`Follower::step_ik`]).
pub fn run_ik(follower: &mut Follower, leader: &[Vec<f64>], meter: &mut Meter) -> Trace {
    let mut trace = Trace::default();
    let mut ik = follower.ik_baseline();
    for ql in leader {
        follower.set_leader(Some(ql)).expect("scripted leader fits");
        let r = follower.step_ik(&mut ik);
        trace.d_c.push(r.d_c);
        trace.clamped += usize::from(r.clamped > 0);
        let (q, qd) = (follower.q.clone(), follower.qd.clone());
        meter.record(&mut trace, &q, &qd, follower.expert_poses());
    }
    trace
}
