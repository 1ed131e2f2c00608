//! Forward kinematics (link poses for a configuration) and its adjoint: the reverse pass that maps
//! world-frame gradients on link poses to a gradient on the configuration.

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};

use super::model::{Configuration, JointKind, KinematicModel};

/// A world-frame gradient on one link pose: d f / d p (linear) and d f / d w (angular, left
/// perturbation `exp(w) R`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LinkGradient {
    /// Gradient with respect to the link origin.
    pub linear: Vector3<f64>,
    /// Gradient with respect to a world-frame rotation of the link.
    pub angular: Vector3<f64>,
}

/// Forward kinematics with reusable buffers, so the hot path never allocates.
#[derive(Clone, Debug, Default)]
pub struct ForwardKinematics {
    /// World pose of each link (indexed like [`KinematicModel::links`]) after [`Self::update`].
    pub link_poses: Vec<Isometry3<f64>>,
    /// Wrench accumulators of the reverse pass (force, moment about the world origin).
    wrench: Vec<(Vector3<f64>, Vector3<f64>)>,
}

/// Motion of a joint for its coordinates (child frame in the joint frame).
fn joint_motion(kind: &JointKind, q: &[f64]) -> Isometry3<f64> {
    match kind {
        JointKind::Fixed => Isometry3::identity(),
        JointKind::Revolute { axis } | JointKind::Continuous { axis } => Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(axis, q[0]),
        ),
        JointKind::Prismatic { axis } => Isometry3::from_parts(
            Translation3::from(axis.into_inner() * q[0]),
            UnitQuaternion::identity(),
        ),
        JointKind::Spherical => Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_scaled_axis(Vector3::new(q[0], q[1], q[2])),
        ),
    }
}

/// Left Jacobian of SO(3): exp(r + d) = exp(J_l(r) d) exp(r) to first order.
fn so3_left_jacobian(r: &Vector3<f64>) -> Matrix3<f64> {
    let theta2 = r.norm_squared();
    let k = r.cross_matrix();
    if theta2 < 1e-12 {
        return Matrix3::identity() + k * 0.5 + k * k / 6.0;
    }
    let theta = theta2.sqrt();
    Matrix3::identity()
        + k * ((1.0 - theta.cos()) / theta2)
        + k * k * ((theta - theta.sin()) / (theta2 * theta))
}

impl ForwardKinematics {
    /// Buffers sized for `model`.
    pub fn new(model: &KinematicModel) -> Self {
        Self {
            link_poses: vec![Isometry3::identity(); model.links().len()],
            wrench: vec![(Vector3::zeros(), Vector3::zeros()); model.links().len()],
        }
    }

    /// Computes every link's world pose. The configuration must fit the model
    /// ([`KinematicModel::check_configuration`]); this is the hot path and does not check again.
    pub fn update(&mut self, model: &KinematicModel, config: &Configuration) {
        debug_assert_eq!(config.q.len(), model.nq());
        self.link_poses
            .resize(model.links().len(), Isometry3::identity());
        self.link_poses[model.root()] = config.base;
        for joint in model.joints() {
            let q = &config.q[joint.q_offset..joint.q_offset + joint.kind.dof()];
            let pose = self.link_poses[joint.parent] * joint.origin * joint_motion(&joint.kind, q);
            self.link_poses[joint.child] = pose;
        }
    }

    /// Starts a reverse pass: forgets the gradients added so far.
    pub fn clear_gradients(&mut self, model: &KinematicModel) {
        self.wrench.clear();
        self.wrench
            .resize(model.links().len(), (Vector3::zeros(), Vector3::zeros()));
    }

    /// Adds a world-frame gradient on the pose of `link` ([`Self::update`] must have run), stored as
    /// a wrench about the world origin.
    pub fn add_gradient(&mut self, link: usize, g: LinkGradient) {
        let p = self.link_poses[link].translation.vector;
        let w = &mut self.wrench[link];
        w.0 += g.linear;
        w.1 += g.angular + p.cross(&g.linear);
    }

    /// Maps the gradients added since [`Self::clear_gradients`] to the configuration gradient, laid
    /// out as `[base linear (3), base angular (3, world frame, about the base origin), dq (nq)]`.
    /// Consumes the accumulated wrenches; allocation-free.
    pub fn backpropagate(
        &mut self,
        model: &KinematicModel,
        config: &Configuration,
        out: &mut [f64],
    ) {
        assert_eq!(
            out.len(),
            6 + model.nq(),
            "gradient buffer must hold 6 + nq values"
        );
        let dq = &mut out[6..];
        for joint in model.joints().iter().rev() {
            let (force, moment) = self.wrench[joint.child];
            let parent = &mut self.wrench[joint.parent];
            parent.0 += force;
            parent.1 += moment;
            if joint.kind.dof() == 0 {
                continue;
            }
            let pre = self.link_poses[joint.parent] * joint.origin;
            let o = pre.translation.vector;
            let about_joint = moment - o.cross(&force);
            match &joint.kind {
                JointKind::Revolute { axis } | JointKind::Continuous { axis } => {
                    dq[joint.q_offset] = (pre.rotation * axis.into_inner()).dot(&about_joint);
                }
                JointKind::Prismatic { axis } => {
                    dq[joint.q_offset] = (pre.rotation * axis.into_inner()).dot(&force);
                }
                JointKind::Spherical => {
                    let r = Vector3::new(
                        config.q[joint.q_offset],
                        config.q[joint.q_offset + 1],
                        config.q[joint.q_offset + 2],
                    );
                    let columns =
                        pre.rotation.to_rotation_matrix().matrix() * so3_left_jacobian(&r);
                    let g = columns.transpose() * about_joint;
                    dq[joint.q_offset..joint.q_offset + 3].copy_from_slice(g.as_slice());
                }
                JointKind::Fixed => unreachable!(),
            }
        }
        let (force, moment) = self.wrench[model.root()];
        let pb = config.base.translation.vector;
        out[..3].copy_from_slice(force.as_slice());
        out[3..6].copy_from_slice((moment - pb.cross(&force)).as_slice());
    }
}
