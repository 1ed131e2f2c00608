//! One control cycle of the follower: the newest valid leader state (or none: waiting, stale,
//! refused), every RMP or the IK baseline, the state to publish; the plant and the figures
//! outside the timed part.

use std::time::{Duration, Instant};

use kinecorr_protocol::teleop::{FollowerState, LeaderState, status};
use kinecorr_rmp::ik::DlsIk;
use kinecorr_rmp::{Follower, TeleopConfig};
use kinecorr_sim::RobotWorld;

use crate::report::{Recorder, Report, percentile};

/// How the follower moves.
pub enum Law {
    /// The correspondence RMP in RMPflow.
    Rmp,
    /// The damped-least-squares IK baseline.
    Ik(Box<DlsIk>),
}

/// A follower with its law, its leader's state and the run's figures.
pub struct Teleop {
    /// The follower (its state is what is published).
    pub follower: Follower,
    law: Law,
    /// A simulated follower tracking the commands with PD, and its joint error per cycle.
    sim: Option<RobotWorld>,
    sim_error: Vec<f64>,
    recorder: Option<Recorder>,
    stale_after: Duration,
    period: Duration,
    rate_hz: f64,
    last_valid: Option<Instant>,
    leader_seq: u64,
    state: u8,
    message: String,
    /// The newest valid leader state received since the last cycle.
    newest: Option<LeaderState>,
    cycle: u64,
    received: u64,
    bad: u64,
    stale_cycles: u64,
    overruns: u64,
    cycle_us: Vec<f64>,
}

impl Teleop {
    /// A teleoperation of `follower` by `law` under `cfg`; `sim` drives a simulated follower,
    /// `recorder` keeps the figures a report needs.
    pub fn new(
        follower: Follower,
        law: Law,
        cfg: &TeleopConfig,
        sim: Option<RobotWorld>,
        recorder: Option<Recorder>,
    ) -> Self {
        Self {
            follower,
            law,
            sim,
            sim_error: Vec::new(),
            recorder,
            stale_after: Duration::from_secs_f64(cfg.control.stale_after_s),
            period: Duration::from_secs_f64(1.0 / cfg.control.rate_hz),
            rate_hz: cfg.control.rate_hz,
            last_valid: None,
            leader_seq: 0,
            state: status::WAITING,
            message: String::new(),
            newest: None,
            cycle: 0,
            received: 0,
            bad: 0,
            stale_cycles: 0,
            overruns: 0,
            cycle_us: Vec::new(),
        }
    }

    /// The control period.
    pub fn period(&self) -> Duration {
        self.period
    }

    /// Cycles run so far.
    pub fn cycles(&self) -> u64 {
        self.cycle
    }

    /// Takes one leader message: checked, kept if valid (the last valid one of a cycle is
    /// used), otherwise counted and reported in the follower's status.
    pub fn receive(&mut self, bytes: &[u8]) {
        self.received += 1;
        match crate::leader::check(bytes, &self.follower) {
            Ok(m) => self.newest = Some(m),
            Err(e) => {
                self.bad += 1;
                self.message = e;
                self.state = status::BAD_LEADER;
            }
        }
    }

    /// One control cycle begun at `t0`: the follower state to publish.
    pub fn cycle(&mut self, t0: Instant) -> crate::Result<FollowerState> {
        if let Some(m) = self.newest.take() {
            self.follower.set_leader(Some(&m.q))?;
            self.leader_seq = m.seq;
            self.last_valid = Some(t0);
            self.state = status::FOLLOWING;
            self.message.clear();
        } else if self.state == status::FOLLOWING
            && self.last_valid.is_some_and(|t| t0 - t > self.stale_after)
        {
            self.state = status::STALE;
        }
        if self.state != status::FOLLOWING {
            self.follower.set_leader(None)?;
            self.stale_cycles += u64::from(self.state == status::STALE);
        }
        let d_c = match &mut self.law {
            Law::Rmp => self.follower.step().d_c,
            Law::Ik(ik) => self.follower.step_ik(ik).d_c,
        };
        self.cycle += 1;
        Ok(FollowerState {
            cycle: self.cycle,
            leader_seq: self.leader_seq,
            status: self.state,
            q: self.follower.q.clone(),
            qd: self.follower.qd.clone(),
            d_c,
            message: self.message.clone(),
        })
    }

    /// After a cycle's state is published, `elapsed` after its start: times it, then steps the
    /// plant and records the figures (outside the timed part).
    pub fn after_cycle(&mut self, elapsed: Duration, d_c: f64) {
        self.cycle_us.push(elapsed.as_secs_f64() * 1e6);
        if elapsed > self.period {
            self.overruns += 1;
        }
        if let Some(world) = self.sim.as_mut() {
            world.set_targets(&self.follower.q);
            world.step();
            let q = world.state().config.q;
            self.sim_error.push(
                q.iter()
                    .zip(&self.follower.q)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max),
            );
        }
        if let Some(r) = self.recorder.as_mut() {
            r.record(&mut self.follower, self.cycle, d_c);
        }
    }

    /// One line on the run's cycles and leader messages.
    pub fn summary(&self) -> String {
        let sorted = self.sorted_cycle_us();
        format!(
            "{} cycles: cycle median {:.1} us, p99 {:.1} us, {} overruns; {} leader messages ({} refused)",
            self.cycle,
            percentile(&sorted, 0.5),
            percentile(&sorted, 0.99),
            self.overruns,
            self.received,
            self.bad
        )
    }

    fn sorted_cycle_us(&self) -> Vec<f64> {
        let mut sorted = self.cycle_us.clone();
        sorted.sort_by(f64::total_cmp);
        sorted
    }

    /// The run's report (`follower` and `leader` say how it was run); None without a recorder.
    pub fn report(self, follower: &str, leader: &str) -> Option<Report> {
        let sorted = self.sorted_cycle_us();
        let r = self.recorder?;
        let sim_error = self.sim_error;
        Some(Report {
            follower: follower.to_owned(),
            leader: leader.to_owned(),
            rate_hz: self.rate_hz,
            cycles: self.cycle,
            cycle_us_median: percentile(&sorted, 0.5),
            cycle_us_p99: percentile(&sorted, 0.99),
            cycle_us_max: sorted.last().copied().unwrap_or(0.0),
            overruns: self.overruns,
            leader_messages: self.received,
            bad_leader_messages: self.bad,
            stale_cycles: self.stale_cycles,
            rmp_nodes: self.follower.flow().nodes().len(),
            tracking: r.trace.summary(),
            urdf_obstacle_distance_min: r
                .urdf_obstacle
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min),
            urdf_self_distance_min: r.urdf_self.iter().copied().fold(f64::INFINITY, f64::min),
            trace: r.trace,
            urdf_obstacle_distance: r.urdf_obstacle,
            urdf_self_distance: r.urdf_self,
            frames: r.frames,
            sim_tracking_error_max: (!sim_error.is_empty())
                .then(|| sim_error.iter().copied().fold(0.0, f64::max)),
            sim_tracking_error_mean: (!sim_error.is_empty())
                .then(|| sim_error.iter().sum::<f64>() / sim_error.len() as f64),
            sim_tracking_error: sim_error,
        })
    }
}
