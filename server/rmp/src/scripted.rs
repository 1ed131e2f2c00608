//! The built-in scripted leader: Panda hand paths (reach, circle, pick and place) turned into
//! joint trajectories by IK on the leader itself, for demos, tests and the benchmark.

use std::f64::consts::PI;

use nalgebra::{Isometry3, Translation3, Vector3};
use serde::{Deserialize, Serialize};

use kinecorr_correspondence::{Configuration, KinematicModel};

use crate::error::{Error, Result};
use crate::ik::DlsIk;
use crate::maps::ArmKinematics;

/// A scripted motion of the leader's hand.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Motion {
    /// Forward and down from home and back.
    Reach,
    /// A circle of 0.12 m radius in the vertical plane across the arm, in front of home.
    Circle,
    /// From a pick point on the left to a place point on the right over a straight line at
    /// mid height (where `configs/teleop.toml` can put an obstacle in the follower's world).
    PickPlace,
    /// Out to 0.3 m beyond the leader's own home reach: with a large calibration scale the
    /// follower cannot follow (the unreachable case).
    Overreach,
}

impl Motion {
    /// Every motion, for listings.
    pub const ALL: [Motion; 4] = [
        Motion::Reach,
        Motion::Circle,
        Motion::PickPlace,
        Motion::Overreach,
    ];

    /// Its name in configs and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Motion::Reach => "reach",
            Motion::Circle => "circle",
            Motion::PickPlace => "pick_place",
            Motion::Overreach => "overreach",
        }
    }

    /// Parses a name.
    pub fn from_name(s: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| {
                Error::config(
                    "motion",
                    format!(
                        "{s:?}: expected one of {}",
                        Self::ALL.map(|m| m.name()).join(", ")
                    ),
                )
            })
    }

    /// Duration, s.
    pub fn duration(self) -> f64 {
        match self {
            Motion::Reach | Motion::Circle | Motion::Overreach => 4.0,
            Motion::PickPlace => 6.0,
        }
    }

    /// The hand position at time t, given the home hand position (smooth, starts and ends at home).
    fn hand(self, t: f64, home: &Vector3<f64>) -> Vector3<f64> {
        let s = (t / self.duration()).clamp(0.0, 1.0);
        let bump = 0.5 - 0.5 * (2.0 * PI * s).cos(); // 0 -> 1 -> 0
        match self {
            Motion::Reach => home + Vector3::new(0.15, 0.0, -0.25) * bump,
            Motion::Overreach => home + Vector3::new(0.3, 0.0, 0.0) * bump,
            Motion::Circle => {
                // Ease in to the circle's top, go round once, ease out.
                let r = 0.12;
                let ease = (4.0 * bump).min(1.0);
                let a = 2.0 * PI * s;
                home + Vector3::new(0.0, r * a.sin(), r * (a.cos() - 1.0)) * ease
            }
            Motion::PickPlace => {
                // home -> pick (left, low) -> lift -> across -> place (right, low) -> home.
                let pick = home + Vector3::new(0.0, 0.3, -0.3);
                let place = home + Vector3::new(0.0, -0.3, -0.3);
                let seg = |a: &Vector3<f64>, b: &Vector3<f64>, u: f64| {
                    let w = 0.5 - 0.5 * (PI * u.clamp(0.0, 1.0)).cos();
                    a + (b - a) * w
                };
                let k = s * 4.0;
                if k < 1.0 {
                    seg(home, &pick, k)
                } else if k < 3.0 {
                    seg(&pick, &place, (k - 1.0) / 2.0)
                } else {
                    seg(&place, home, k - 3.0)
                }
            }
        }
    }
}

/// The leader rests at home this long after each motion, s (the follower catches up).
pub const HOLD_S: f64 = 2.0;

/// A leader joint trajectory sampled at `rate_hz`, solved by IK from `home` (warm-started each
/// sample), then [`HOLD_S`] at home; the hand keeps its home orientation.
pub fn trajectory(
    leader: &KinematicModel,
    home: &Configuration,
    tool_link: &str,
    motion: Motion,
    rate_hz: f64,
) -> Result<Vec<Vec<f64>>> {
    let tool = leader
        .link_index(tool_link)
        .ok_or_else(|| Error::config("leader tool", format!("no link {tool_link:?}")))?;
    let limits: Vec<(f64, f64)> = leader
        .actuated_joints()
        .map(|j| j.limits.map_or((-PI, PI), |l| (l.lower, l.upper)))
        .collect();
    let mut ik = DlsIk::new(
        ArmKinematics::new(leader.clone(), home.base),
        tool,
        0.05,
        0.3,
    );
    let home_pose = ik.tool_pose(&home.q);
    let steps = ((motion.duration() + HOLD_S) * rate_hz).round() as usize;
    let mut q = home.q.clone();
    let mut out = Vec::with_capacity(steps + 1);
    // Joints the IK must not move (gripper fingers): their limits pinned at home.
    let arm_joints: Vec<bool> = leader
        .actuated_joints()
        .map(|j| !j.name.contains("finger"))
        .collect();
    let pinned: Vec<(f64, f64)> = limits
        .iter()
        .zip(&arm_joints)
        .zip(&home.q)
        .map(|((l, arm), h)| if *arm { *l } else { (*h, *h) })
        .collect();
    for k in 0..=steps {
        let t = k as f64 / rate_hz;
        let p = motion.hand(t, &home_pose.translation.vector);
        let target = Isometry3::from_parts(Translation3::from(p), home_pose.rotation);
        ik.solve(&mut q, &target, &pinned, 20, 0.05);
        out.push(q.clone());
    }
    Ok(out)
}
