//! The figures of a teleoperation run: cycle timings, leader messages, tracking, the follower's
//! clearances measured with its URDF's collision shapes, and both arms' nodes for pictures.

use kinecorr_rmp::episode::{Meter, Summary, Trace};
use kinecorr_rmp::geometry::Obstacle;
use kinecorr_rmp::{Follower, TeleopConfig};
use kinecorr_sim::Clearance;
use nalgebra::Isometry3;
use serde::Serialize;

/// What `kinecorr teleop --report` writes (JSON).
#[derive(Serialize)]
pub struct Report {
    /// The follower law: rmp or ik.
    pub follower: String,
    /// The leader: zenoh or scripted:<motion>.
    pub leader: String,
    /// The control rate, Hz.
    pub rate_hz: f64,
    /// Cycles run.
    pub cycles: u64,
    /// Whole cycle: read the leader, every RMP, resolve, integrate, publish.
    pub cycle_us_median: f64,
    /// The same, 99th percentile.
    pub cycle_us_p99: f64,
    /// The same, the longest.
    pub cycle_us_max: f64,
    /// Cycles that overran the period.
    pub overruns: u64,
    /// Leader messages received.
    pub leader_messages: u64,
    /// Of those, refused (malformed, another version, out of limits).
    pub bad_leader_messages: u64,
    /// Cycles run with a stale leader (no valid message for `control.stale_after_s`).
    pub stale_cycles: u64,
    /// Nodes of the RMP tree.
    pub rmp_nodes: usize,
    /// Tracking figures of the trace.
    pub tracking: Summary,
    /// Smallest distances measured with the URDF's collision shapes (not the RMPs' spheres),
    /// m, negative inside: to the obstacles, between links more than `skip_neighbours` apart.
    pub urdf_obstacle_distance_min: f64,
    /// The smallest distance between the follower's own links, m.
    pub urdf_self_distance_min: f64,
    /// d_C and tracking per cycle.
    pub trace: Trace,
    /// The distance to the obstacles per cycle.
    pub urdf_obstacle_distance: Vec<f64>,
    /// The distance between the follower's own links per cycle.
    pub urdf_self_distance: Vec<f64>,
    /// Both arms' graph nodes at 25 Hz, for pictures (`scripts/draw_teleop.py`).
    pub frames: Frames,
    /// With a simulated follower: the largest joint error of the simulated arm against the
    /// commands per cycle (rad), and its maximum and mean over the run.
    pub sim_tracking_error: Vec<f64>,
    /// Its maximum.
    pub sim_tracking_error_max: Option<f64>,
    /// Its mean.
    pub sim_tracking_error_mean: Option<f64>,
}

/// Node positions of both arms over time (the leader's placed in the follower's world).
#[derive(Serialize, Default)]
pub struct Frames {
    /// Frames per second.
    pub rate_hz: f64,
    /// The leader graph's edges.
    pub leader_edges: Vec<[usize; 2]>,
    /// The follower graph's edges.
    pub follower_edges: Vec<[usize; 2]>,
    /// X*: (leader node, follower node).
    pub pairs: Vec<(usize, usize)>,
    /// The leader's nodes per frame (in the follower's world).
    pub leader: Vec<Vec<[f64; 3]>>,
    /// The follower's nodes per frame.
    pub follower: Vec<Vec<[f64; 3]>>,
    /// The home anchor added to each leader node (subtract it to draw the leader's own shape).
    pub leader_anchor: Vec<[f64; 3]>,
    /// The obstacles, as configured.
    pub obstacles: Vec<Obstacle>,
}

/// The value at fraction `p` of `sorted` (0 when empty).
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

/// The per-cycle figures that only a report needs (tracking, clearances, frames).
pub struct Recorder {
    meter: Meter,
    clearance: Clearance,
    pub(crate) trace: Trace,
    pub(crate) urdf_obstacle: Vec<f64>,
    pub(crate) urdf_self: Vec<f64>,
    pub(crate) frames: Frames,
    frame_every: u64,
}

fn xyz(p: &Isometry3<f64>) -> [f64; 3] {
    let v = p.translation.vector;
    [v.x, v.y, v.z]
}

impl Recorder {
    /// A recorder for `follower` under `cfg`, measuring clearances with `clearance`.
    pub fn new(follower: &Follower, cfg: &TeleopConfig, clearance: Clearance) -> Self {
        let frames = Frames {
            rate_hz: 25.0,
            leader_edges: follower.calibration.leader.topology().edges.clone(),
            follower_edges: follower.calibration.follower.topology().edges.clone(),
            pairs: follower.calibration.correspondence().pairs.clone(),
            obstacles: cfg.obstacle.clone(),
            leader_anchor: follower
                .calibration
                .place
                .anchor
                .iter()
                .map(|a| [a.x, a.y, a.z])
                .collect(),
            ..Frames::default()
        };
        let frame_every = ((cfg.control.rate_hz / frames.rate_hz).round() as u64).max(1);
        Self {
            meter: Meter::new(
                follower,
                &cfg.obstacle,
                cfg.rmp.self_collision.skip_neighbours,
            ),
            clearance,
            trace: Trace::default(),
            urdf_obstacle: Vec::new(),
            urdf_self: Vec::new(),
            frames,
            frame_every,
        }
    }

    /// Records cycle `cycle` (counted from 1) of `follower`, whose d_C was `d_c`.
    pub fn record(&mut self, follower: &mut Follower, cycle: u64, d_c: f64) {
        self.trace.d_c.push(d_c);
        let (q, qd, expert) = (
            follower.q.clone(),
            follower.qd.clone(),
            follower.expert_poses().to_vec(),
        );
        self.meter.record(&mut self.trace, &q, &qd, &expert);
        let (o, own) = self.clearance.distances(follower.link_poses());
        self.urdf_obstacle.push(o);
        self.urdf_self.push(own);
        if cycle % self.frame_every == 1 || self.frame_every == 1 {
            self.frames
                .leader
                .push(follower.expert_poses().iter().map(xyz).collect());
            let node_links = follower.calibration.follower.node_links().to_vec();
            let poses = follower.link_poses();
            self.frames
                .follower
                .push(node_links.iter().map(|&l| xyz(&poses[l])).collect());
        }
    }
}
