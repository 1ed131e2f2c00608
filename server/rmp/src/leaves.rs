//! The leaf policies: the correspondence RMP of the paper's Eq. 5, barriers for joint limits,
//! obstacles and self-collision, a joint velocity limit and damping.

use nalgebra::{DMatrix, DVector, Isometry3};
use serde::{Deserialize, Serialize};

use kinecorr_correspondence::{
    Configuration, Correspondence, Embodiment, ForwardKinematics, PoseMetric,
};

use crate::flow::Policy;

/// What the leaves read each cycle besides their own state: where the leader's nodes are.
#[derive(Clone, Debug, Default)]
pub struct Context {
    /// The leader's node poses placed in the follower's world (calibrated), one per leader node.
    pub expert: Vec<Isometry3<f64>>,
    /// False while the leader is stale or invalid: the correspondence RMP lets go and the
    /// follower comes to rest under its other RMPs.
    pub leader_valid: bool,
    /// This cycle's sphere states (the collision maps read them).
    pub spheres: Vec<crate::maps::SphereState>,
    /// Where the follower was when the leader went stale: held there meanwhile.
    pub hold: Vec<f64>,
}

impl crate::maps::SphereSource for Context {
    fn spheres(&self) -> &[crate::maps::SphereState] {
        &self.spheres
    }
}

/// Gains of the correspondence RMP.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CorrespondenceGains {
    /// K_p on grad_q d_C.
    pub kp: f64,
    /// K_v on qd.
    pub kv: f64,
    /// a in M = (a |grad_q d_C| + eps) I.
    pub metric_scale: f64,
    /// eps in M.
    pub metric_floor: f64,
}

impl Default for CorrespondenceGains {
    fn default() -> Self {
        Self {
            kp: 300.0,
            kv: 30.0,
            metric_scale: 10.0,
            metric_floor: 0.5,
        }
    }
}

/// Eq. 5: f = -K_p grad_q d_C - K_v qd, M = (a |grad_q d_C| + eps) I, on the configuration space.
pub struct CorrespondenceRmp {
    follower: Embodiment,
    correspondence: Correspondence,
    metric: PoseMetric,
    gains: CorrespondenceGains,
    config: Configuration,
    fk: ForwardKinematics,
    gradient: Vec<f64>,
    /// d_C at the last evaluation, m.
    pub last_d_c: f64,
}

impl CorrespondenceRmp {
    /// The RMP of `follower` (root at `base`) following the leader through X*.
    pub fn new(
        follower: Embodiment,
        base: Isometry3<f64>,
        correspondence: Correspondence,
        metric: PoseMetric,
        gains: CorrespondenceGains,
    ) -> Self {
        let model = follower.model();
        let mut config = model.zero_configuration();
        config.base = base;
        let fk = ForwardKinematics::new(model);
        let gradient = vec![0.0; 6 + model.nq()];
        Self {
            follower,
            correspondence,
            metric,
            gains,
            config,
            fk,
            gradient,
            last_d_c: 0.0,
        }
    }

    /// d_C and grad_q d_C (nq values) at joint coordinates `q`.
    pub fn divergence_and_gradient(
        &mut self,
        expert: &[Isometry3<f64>],
        q: &[f64],
    ) -> (f64, &[f64]) {
        self.config.q.copy_from_slice(q);
        let d = self.correspondence.divergence_and_gradient(
            &self.metric,
            expert,
            &self.follower,
            &self.config,
            &mut self.fk,
            &mut self.gradient,
        );
        (d, &self.gradient[6..])
    }
}

impl Policy<Context> for CorrespondenceRmp {
    fn eval(
        &mut self,
        ctx: &Context,
        x: &[f64],
        xd: &[f64],
        f: &mut DVector<f64>,
        m: &mut DMatrix<f64>,
    ) {
        let (kp, kv) = (self.gains.kp, self.gains.kv);
        let (a, eps) = (self.gains.metric_scale, self.gains.metric_floor);
        m.fill_with_identity();
        if !ctx.leader_valid {
            // No leader: the same law on the distance to where the follower was, so it stops
            // and stays (the gradient of |q - hold|^2 / 2 in place of d_C's).
            let norm = x
                .iter()
                .zip(&ctx.hold)
                .map(|(q, h)| (q - h).powi(2))
                .sum::<f64>()
                .sqrt();
            for k in 0..x.len() {
                f[k] = -kp * (x[k] - ctx.hold[k]) - kv * xd[k];
            }
            *m *= a * norm + eps;
            return;
        }
        let (d, g) = self.divergence_and_gradient(&ctx.expert, x);
        let norm = g.iter().map(|v| v * v).sum::<f64>().sqrt();
        for k in 0..x.len() {
            f[k] = -kp * g[k] - kv * xd[k];
        }
        *m *= a * norm + eps;
        self.last_d_c = d;
    }
}

/// A one-dimensional barrier on a distance x (to a joint limit, an obstacle, another link),
/// felt only within `range`: with w = ((range - x) / range)^2 for x < range (0 beyond, growing
/// past contact), acceleration a = w (gain - damping min(xd, 0)) and metric
/// M = weight w (floor + (1 - floor) s(xd)), s a smooth step that is 1 when approaching
/// (xd < 0) and 0 when leaving: the barrier matters only near and toward contact, and not at
/// all beyond its range (so it does not shift where the follower settles).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Barrier {
    /// Repulsive acceleration at contact (units of x per s^2).
    pub gain: f64,
    /// Damping of the approach speed near contact (1/s).
    pub damping: f64,
    /// Distance within which the barrier acts (units of x).
    pub range: f64,
    /// Metric weight at contact.
    pub weight: f64,
    /// Fraction of the weight kept while moving away.
    pub floor: f64,
}

impl Barrier {
    /// Barrier defaults for obstacles (m): felt within 0.2 m, braking hard on approach.
    pub fn obstacles() -> Self {
        Self {
            gain: 20.0,
            damping: 60.0,
            range: 0.2,
            weight: 50.0,
            floor: 0.05,
        }
    }
    /// Barrier defaults for self-collision (m): short range, since some link pairs (the UR10e's
    /// forearm and last wrist) sit 5 cm apart by design.
    pub fn self_collision() -> Self {
        Self {
            gain: 20.0,
            damping: 30.0,
            range: 0.04,
            weight: 50.0,
            floor: 0.05,
        }
    }
    /// Barrier defaults for a joint's distance to its limit (rad): felt within 0.3 rad.
    pub fn radians() -> Self {
        Self {
            gain: 30.0,
            damping: 30.0,
            range: 0.3,
            weight: 50.0,
            floor: 0.05,
        }
    }
}

impl Default for Barrier {
    fn default() -> Self {
        Self::obstacles()
    }
}

impl<C> Policy<C> for Barrier {
    fn eval(&mut self, _: &C, x: &[f64], xd: &[f64], f: &mut DVector<f64>, m: &mut DMatrix<f64>) {
        if x[0] >= self.range {
            return;
        }
        let w = ((self.range - x[0]) / self.range).powi(2).min(1e6);
        let approach = 1.0 / (1.0 + (xd[0] / 0.02).exp());
        let accel = w * (self.gain - self.damping * xd[0]);
        let metric = self.weight * w * (self.floor + (1.0 - self.floor) * approach);
        m[(0, 0)] = metric;
        f[0] = metric * accel;
    }
}

/// Keeps a joint's speed under `limit`: above `onset * limit` it brakes with `gain` per s, with
/// a metric that rises steeply toward the limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VelocityLimit {
    /// rad/s.
    pub limit: f64,
    /// Fraction of the limit where braking starts.
    pub onset: f64,
    /// Braking gain, 1/s.
    pub gain: f64,
    /// Metric weight at the limit.
    pub weight: f64,
}

impl<C> Policy<C> for VelocityLimit {
    fn eval(&mut self, _: &C, _: &[f64], xd: &[f64], f: &mut DVector<f64>, m: &mut DMatrix<f64>) {
        let v = xd[0];
        let excess = (v.abs() - self.onset * self.limit).max(0.0);
        let share = (v.abs() / self.limit).min(2.0);
        let metric = self.weight * share.powi(4);
        m[(0, 0)] = metric;
        f[0] = -metric * self.gain * excess * v.signum();
    }
}

/// f = -gain qd, M = weight I: the damping RMP (keeps the resolve well posed and the arm calm).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Damping {
    /// 1/s.
    pub gain: f64,
    /// Metric weight.
    pub weight: f64,
}

impl Default for Damping {
    fn default() -> Self {
        Self {
            gain: 2.0,
            weight: 0.1,
        }
    }
}

impl<C> Policy<C> for Damping {
    fn eval(&mut self, _: &C, _: &[f64], xd: &[f64], f: &mut DVector<f64>, m: &mut DMatrix<f64>) {
        m.fill_with_identity();
        *m *= self.weight;
        for k in 0..xd.len() {
            f[k] = -self.weight * self.gain * xd[k];
        }
    }
}
