//! The observation, term by term (`OBSERVATION`): each term's name, meaning, size and writer,
//! so that a term added here is written, sized and described in one entry, and the deployment
//! contract reads the same table.

use nalgebra::Vector3;

use super::Env;

/// What an observation's size depends on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ObservationDims {
    /// Joint coordinates (= actions).
    pub nq: usize,
    /// Matched person nodes (X*'s pairs).
    pub matched: usize,
    /// Reference frames ahead.
    pub lookahead: usize,
    /// Clips imitated.
    pub clips: usize,
}

/// One term of the observation: its name, what it holds (units, frame), how many values it
/// writes and how. The observation is the terms in [`OBSERVATION`]'s order.
pub struct ObservationTerm {
    /// Its name (the deployment contract's).
    pub name: &'static str,
    /// Units, frame and order of its values.
    pub meaning: &'static str,
    /// Values it writes.
    pub size: fn(&ObservationDims) -> usize,
    pub(super) write: fn(&Env, &mut dyn FnMut(f64)),
}

fn base_inverse(e: &Env) -> nalgebra::UnitQuaternion<f64> {
    e.state.config.base.rotation.inverse()
}

/// The observation, term by term: a term added here is written, sized and described.
pub const OBSERVATION: &[ObservationTerm] = &[
    ObservationTerm {
        name: "base_height",
        meaning: "the root link's height above the ground, m",
        size: |_| 1,
        write: |e, put| put(e.state.config.base.translation.vector.z),
    },
    ObservationTerm {
        name: "gravity",
        meaning: "the unit vector of gravity (world -z) in the root link's frame (x, y, z)",
        size: |_| 3,
        write: |e, put| {
            for v in (base_inverse(e) * Vector3::new(0.0, 0.0, -1.0)).iter() {
                put(*v);
            }
        },
    },
    ObservationTerm {
        name: "base_linear_velocity",
        meaning: "the root link's linear velocity in its own frame (x, y, z), m/s",
        size: |_| 3,
        write: |e, put| {
            for v in (base_inverse(e) * e.state.base_linear_velocity).iter() {
                put(*v);
            }
        },
    },
    ObservationTerm {
        name: "base_angular_velocity",
        meaning: "the root link's angular velocity in its own frame (x, y, z), rad/s",
        size: |_| 3,
        write: |e, put| {
            for v in (base_inverse(e) * e.state.base_angular_velocity).iter() {
                put(*v);
            }
        },
    },
    ObservationTerm {
        name: "joint_positions",
        meaning: "joint positions minus the standing pose, the contract's joint order, rad",
        size: |d| d.nq,
        write: |e, put| {
            for (q, q0) in e.state.config.q.iter().zip(&e.shared.standing) {
                put(q - q0);
            }
        },
    },
    ObservationTerm {
        name: "joint_velocities",
        meaning: "joint velocities, the contract's joint order, rad/s",
        size: |d| d.nq,
        write: |e, put| {
            for v in &e.state.joint_velocities {
                put(*v);
            }
        },
    },
    ObservationTerm {
        name: "last_action",
        meaning: "the previous control step's action as the policy gave it (0 after a reset)",
        size: |d| d.nq,
        write: |e, put| {
            for a in &e.last_action {
                put(*a as f64);
            }
        },
    },
    ObservationTerm {
        name: "phase",
        meaning: "sin and cos of 2 pi times the reference frame's place in the clip's cycle",
        size: |_| 2,
        write: |e, put| {
            let phase = 2.0 * std::f64::consts::PI * e.phase();
            put(phase.sin());
            put(phase.cos());
        },
    },
    ObservationTerm {
        name: "reference_nodes",
        meaning: "per lookahead (control steps ahead), per matched person node (X*'s order): the node's position minus the root's, in the root link's frame (x, y, z), m",
        size: |d| 3 * d.matched * d.lookahead,
        write: |e, put| {
            let (base, inv) = (&e.state.config.base, base_inverse(e));
            let reference = e.reference();
            let last = reference.len() - 1;
            for &ahead in &e.shared.config.reference_lookahead {
                let frame = &reference.expert[(e.frame + ahead).min(last)];
                for &i in &e.shared.matched_expert {
                    for v in (inv * (frame[i].translation.vector - base.translation.vector)).iter()
                    {
                        put(*v);
                    }
                }
            }
        },
    },
    ObservationTerm {
        name: "clip",
        meaning: "the clip imitated, one-hot in the session's clip order (absent with one clip)",
        size: |d| if d.clips > 1 { d.clips } else { 0 },
        write: |e, put| {
            let clips = e.shared.clips.len();
            if clips > 1 {
                for c in 0..clips {
                    put(if c == e.clip { 1.0 } else { 0.0 });
                }
            }
        },
    },
];

/// Observation size for a task imitating `clips` clips: the terms' sizes summed.
pub fn observation_size(nq: usize, matched: usize, lookahead: usize, clips: usize) -> usize {
    let d = ObservationDims {
        nq,
        matched,
        lookahead,
        clips,
    };
    OBSERVATION.iter().map(|t| (t.size)(&d)).sum()
}
