//! States another simulator stepped (an `Evaluate` request) as the task's `ExternalState`s:
//! every array's length checked against the states and the robot's joints, and named when wrong.

use kinecorr_protocol::Evaluate;
use kinecorr_task::ExternalState;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};

/// The states of `r`, for a robot with `nq` joints; or what was wrong, naming the field.
pub(crate) fn external_states(r: &Evaluate, nq: usize) -> Result<Vec<ExternalState>, String> {
    let m = r.envs.len();
    let lengths = [
        ("clip", r.clip.len(), 1),
        ("frame", r.frame.len(), 1),
        ("base", r.base.len(), 7),
        ("base_velocity", r.base_velocity.len(), 6),
        ("q", r.q.len(), nq),
        ("qd", r.qd.len(), nq),
        ("action", r.action.len(), nq),
        ("previous_action", r.previous_action.len(), nq),
    ];
    for (field, len, per) in lengths {
        if len != m * per {
            return Err(format!(
                "Evaluate.{field}: {len} values; expected {m} states (one per entry of envs) x {per}"
            ));
        }
    }
    let mut out = Vec::with_capacity(m);
    for k in 0..m {
        let b = &r.base[7 * k..7 * k + 7];
        let q = Quaternion::new(b[6], b[3], b[4], b[5]);
        let norm = q.norm();
        // Written so that a NaN norm fails too.
        if !(norm - 1.0).abs().lt(&1e-3) {
            return Err(format!(
                "Evaluate.base (state {k}): the quaternion (qx, qy, qz, qw) = ({}, {}, {}, {}) has norm {norm}; expected a unit quaternion",
                b[3], b[4], b[5], b[6]
            ));
        }
        let v = &r.base_velocity[6 * k..6 * k + 6];
        let row = |a: &[f64]| a[nq * k..nq * (k + 1)].to_vec();
        let row32 = |a: &[f32]| a[nq * k..nq * (k + 1)].to_vec();
        out.push(ExternalState {
            clip: r.clip[k] as usize,
            frame: r.frame[k] as usize,
            config: kinecorr_correspondence::Configuration {
                base: Isometry3::from_parts(
                    Translation3::new(b[0], b[1], b[2]),
                    UnitQuaternion::new_normalize(q),
                ),
                q: row(&r.q),
            },
            base_linear_velocity: Vector3::new(v[0], v[1], v[2]),
            base_angular_velocity: Vector3::new(v[3], v[4], v[5]),
            joint_velocities: row(&r.qd),
            action: row32(&r.action),
            previous_action: row32(&r.previous_action),
        });
    }
    Ok(out)
}
