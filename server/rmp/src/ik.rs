//! The baseline: a damped-least-squares end-effector IK follower (tool pose only; it ignores
//! the other joints, the obstacles and self-collision). Also drives the scripted leader.

use nalgebra::{DMatrix, DVector, Isometry3, Vector3};

use crate::maps::ArmKinematics;

/// Damped least squares on a tool link's pose: dq = J^T (J J^T + lambda^2 I)^-1 e, e the
/// position error and the rotation error (axis-angle, weighted by `rotation_weight` m/rad).
pub struct DlsIk {
    /// The arm.
    pub arm: ArmKinematics,
    /// The tool link.
    pub tool: usize,
    /// Damping lambda.
    pub lambda: f64,
    /// Metres per radian of the orientation error (0: position only).
    pub rotation_weight: f64,
    jp: DMatrix<f64>,
    jw: DMatrix<f64>,
}

impl DlsIk {
    /// IK on `tool` of `arm`.
    pub fn new(arm: ArmKinematics, tool: usize, lambda: f64, rotation_weight: f64) -> Self {
        let n = arm.model.nq();
        Self {
            arm,
            tool,
            lambda,
            rotation_weight,
            jp: DMatrix::zeros(3, n),
            jw: DMatrix::zeros(3, n),
        }
    }

    /// The tool pose at `q`.
    pub fn tool_pose(&mut self, q: &[f64]) -> Isometry3<f64> {
        self.arm.update(q)[self.tool]
    }

    /// One DLS step toward `target` from `q`: the joint change (unclamped).
    pub fn step(&mut self, q: &[f64], target: &Isometry3<f64>) -> DVector<f64> {
        let n = q.len();
        let p = self
            .arm
            .point_jacobian(q, self.tool, &Vector3::zeros(), &mut self.jp);
        self.arm.angular_jacobian(q, self.tool, &mut self.jw);
        let rotation = self.arm.update(q)[self.tool].rotation;
        let ep = target.translation.vector - p;
        let ew = (target.rotation * rotation.inverse()).scaled_axis();
        let rw = self.rotation_weight;
        let rows = if rw > 0.0 { 6 } else { 3 };
        let mut j = DMatrix::zeros(rows, n);
        let mut e = DVector::zeros(rows);
        for c in 0..n {
            for r in 0..3 {
                j[(r, c)] = self.jp[(r, c)];
                if rw > 0.0 {
                    j[(3 + r, c)] = rw * self.jw[(r, c)];
                }
            }
        }
        for r in 0..3 {
            e[r] = ep[r];
            if rw > 0.0 {
                e[3 + r] = rw * ew[r];
            }
        }
        let mut a = &j * j.transpose();
        for r in 0..rows {
            a[(r, r)] += self.lambda * self.lambda;
        }
        let y = a
            .cholesky()
            .map(|c| c.solve(&e))
            .unwrap_or_else(|| DVector::zeros(rows));
        j.transpose() * y
    }

    /// Iterates [`Self::step`] from `q` (at most `iterations`, each change clamped to
    /// `max_step` rad and the joints to `limits`) and returns the final position error, m.
    pub fn solve(
        &mut self,
        q: &mut [f64],
        target: &Isometry3<f64>,
        limits: &[(f64, f64)],
        iterations: usize,
        max_step: f64,
    ) -> f64 {
        for _ in 0..iterations {
            let dq = self.step(q, target);
            let big = dq.amax();
            let s = if big > max_step { max_step / big } else { 1.0 };
            for k in 0..q.len() {
                q[k] = (q[k] + s * dq[k]).clamp(limits[k].0, limits[k].1);
            }
            if big < 1e-9 {
                break;
            }
        }
        (self.tool_pose(q).translation.vector - target.translation.vector).norm()
    }
}
