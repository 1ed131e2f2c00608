//! Replies built from the task's results: errors, the step record on the wire, snapshots.
//! The one place where a task's types become protocol messages.

use kinecorr_protocol::{ErrorReply, Evaluated, Inspected, Reply, Stepped};
use kinecorr_task::BatchEnv;
use kinecorr_task::Evaluation;

pub(crate) fn error(code: u32, fatal: bool, message: impl Into<String>) -> Reply {
    Reply::Error(ErrorReply {
        code,
        fatal,
        message: message.into(),
    })
}

/// The Stepped reply for one step of a batch whose observations are `width` wide.
pub(crate) fn stepped(out: kinecorr_task::StepOutput, width: usize) -> Stepped {
    let done = out
        .terminated
        .iter()
        .zip(&out.truncated)
        .map(|(a, b)| *a || *b);
    let (final_envs, final_observation) = Stepped::finals(&out.final_observation, done, width);
    Stepped {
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
    }
}

/// The Inspected reply for snapshots of `batch`'s envs.
pub(crate) fn inspected(
    batch: &BatchEnv,
    indices: &[usize],
    snaps: &[kinecorr_task::Snapshot],
) -> Inspected {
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
        base_velocity: Vec::new(),
        qd: Vec::new(),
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
        out.base_velocity.extend(xyz(&s.base_linear_velocity));
        out.base_velocity.extend(xyz(&s.base_angular_velocity));
        out.qd.extend(s.joint_velocities.iter().map(|&v| v as f32));
    }
    out
}

/// The Evaluated reply for a batch's scores of external states.
pub(crate) fn evaluated(observation: Vec<f32>, evaluations: &[Evaluation]) -> Evaluated {
    fn narrow(v: &[f64]) -> Vec<f32> {
        v.iter().map(|&x| x as f32).collect()
    }
    fn points(p: &[nalgebra::Vector3<f64>]) -> Vec<f32> {
        p.iter().flat_map(|v| v.iter().map(|&x| x as f32)).collect()
    }
    let each = |f: fn(&Evaluation) -> Vec<f32>| evaluations.iter().flat_map(f).collect();
    Evaluated {
        observation,
        reward: each(|e| vec![e.result.reward as f32]),
        terms: each(|e| narrow(&e.result.terms)),
        termination: evaluations
            .iter()
            .map(|e| e.result.termination as u8)
            .collect(),
        phase: each(|e| vec![e.result.phase as f32]),
        offset: each(|e| narrow(&e.offset)),
        d_c: each(|e| vec![e.d_c as f32]),
        joint_error: each(|e| vec![e.joint_error as f32]),
        reference_base: each(|e| narrow(e.reference_base.as_slice())),
        robot_nodes: each(|e| points(&e.robot_nodes)),
        reference_nodes: each(|e| points(&e.reference_nodes)),
    }
}
