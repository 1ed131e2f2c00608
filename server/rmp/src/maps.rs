//! The task maps of the follower's tree: the configuration itself, one joint coordinate, a point
//! on a link, and distances of link spheres to obstacles and to each other.

use nalgebra::{DMatrix, Isometry3, Point3, Vector3};

use kinecorr_correspondence::kinematics::LinkGradient;
use kinecorr_correspondence::{Configuration, ForwardKinematics, KinematicModel};

use crate::flow::TaskMap;
use crate::geometry::Obstacle;

/// x = q.
pub struct Identity(pub usize);

impl<C> TaskMap<C> for Identity {
    fn dim(&self) -> usize {
        self.0
    }
    fn eval(&mut self, _: &C, y: &[f64], x: &mut [f64]) {
        x.copy_from_slice(y);
    }
    fn jacobian(&mut self, _: &C, y: &[f64], x: &mut [f64], j: &mut DMatrix<f64>) {
        x.copy_from_slice(y);
        j.fill_with_identity();
    }
    fn curvature(&mut self, _: &C, _: &[f64], _: &[f64], out: &mut [f64]) {
        out.fill(0.0);
    }
}

/// x = sign * (q_k - offset): a joint's distance to a limit (sign +1 with the lower limit, -1
/// with the upper) or the joint itself.
pub struct Coordinate {
    /// Joint coordinate index.
    pub index: usize,
    /// +1 or -1.
    pub sign: f64,
    /// Subtracted before the sign.
    pub offset: f64,
}

impl<C> TaskMap<C> for Coordinate {
    fn dim(&self) -> usize {
        1
    }
    fn eval(&mut self, _: &C, y: &[f64], x: &mut [f64]) {
        x[0] = self.sign * (y[self.index] - self.offset);
    }
    fn jacobian(&mut self, ctx: &C, y: &[f64], x: &mut [f64], j: &mut DMatrix<f64>) {
        TaskMap::<C>::eval(self, ctx, y, x);
        j.fill(0.0);
        j[(0, self.index)] = self.sign;
    }
    fn curvature(&mut self, _: &C, _: &[f64], _: &[f64], out: &mut [f64]) {
        out.fill(0.0);
    }
}

/// Forward kinematics of a fixed-base arm with the buffers its maps reuse.
#[derive(Clone)]
pub struct ArmKinematics {
    /// The model.
    pub model: KinematicModel,
    config: Configuration,
    fk: ForwardKinematics,
    gradient: Vec<f64>,
}

impl ArmKinematics {
    /// The arm with its root at `base` in the world.
    pub fn new(model: KinematicModel, base: Isometry3<f64>) -> Self {
        let mut config = model.zero_configuration();
        config.base = base;
        let fk = ForwardKinematics::new(&model);
        let gradient = vec![0.0; 6 + model.nq()];
        Self {
            model,
            config,
            fk,
            gradient,
        }
    }

    /// Link poses at joint coordinates `q`.
    pub fn update(&mut self, q: &[f64]) -> &[Isometry3<f64>] {
        self.config.q.copy_from_slice(q);
        self.fk.update(&self.model, &self.config);
        &self.fk.link_poses
    }

    /// World position of `local` on `link` at `q`.
    pub fn point(&mut self, q: &[f64], link: usize, local: &Vector3<f64>) -> Vector3<f64> {
        (self.update(q)[link] * Point3::from(*local)).coords
    }
    /// The world point `local` on `link` at `q` and its 3 x nq Jacobian (the library's reverse
    /// pass, once per world axis).
    pub fn point_jacobian(
        &mut self,
        q: &[f64],
        link: usize,
        local: &Vector3<f64>,
        j: &mut DMatrix<f64>,
    ) -> Vector3<f64> {
        let pose = self.update(q)[link];
        let r = pose.rotation * local;
        for axis in 0..3 {
            let e = Vector3::ith(axis, 1.0);
            self.fk.clear_gradients(&self.model);
            self.fk.add_gradient(
                link,
                LinkGradient {
                    linear: e,
                    angular: r.cross(&e),
                },
            );
            self.fk
                .backpropagate(&self.model, &self.config, &mut self.gradient);
            for (k, g) in self.gradient[6..].iter().enumerate() {
                j[(axis, k)] = *g;
            }
        }
        pose.translation.vector + r
    }
    /// Every sphere's state at (q, qd): one forward pass for the positions and Jacobians
    /// (columns axis x (p - joint origin) over the sphere's moving ancestors), two more at
    /// q +- h qd for the curvature terms by second differences.
    pub fn spheres(
        &mut self,
        q: &[f64],
        qd: &[f64],
        spheres: &[crate::geometry::LinkSphere],
        out: &mut Vec<SphereState>,
    ) {
        let n = self.model.nq();
        let speed = qd.iter().map(|v| v * v).sum::<f64>().sqrt();
        let h = if speed > 1e-12 { 1e-4 / speed } else { 0.0 };
        let centres = |me: &mut Self, q: &[f64]| -> Vec<Vector3<f64>> {
            let poses = me.update(q);
            spheres
                .iter()
                .map(|s| (poses[s.link] * Point3::from(s.center)).coords)
                .collect()
        };
        let (plus, minus) = if h > 0.0 {
            let shifted = |s: f64| {
                q.iter()
                    .zip(qd)
                    .map(|(a, b)| a + s * h * b)
                    .collect::<Vec<_>>()
            };
            (centres(self, &shifted(1.0)), centres(self, &shifted(-1.0)))
        } else {
            (Vec::new(), Vec::new())
        };
        self.update(q);
        out.resize_with(spheres.len(), || SphereState {
            p: Vector3::zeros(),
            v: Vector3::zeros(),
            j: DMatrix::zeros(3, n),
            c: Vector3::zeros(),
        });
        for (k, s) in spheres.iter().enumerate() {
            let p = (self.fk.link_poses[s.link] * Point3::from(s.center)).coords;
            let st = &mut out[k];
            st.p = p;
            st.j.fill(0.0);
            let mut link = s.link;
            while let Some(j) = self.model.links()[link].parent_joint {
                let joint = &self.model.joints()[j];
                if let kinecorr_correspondence::kinematics::JointKind::Revolute { axis }
                | kinecorr_correspondence::kinematics::JointKind::Continuous { axis } =
                    &joint.kind
                {
                    let frame = self.fk.link_poses[joint.parent] * joint.origin;
                    let col =
                        (frame.rotation * axis.into_inner()).cross(&(p - frame.translation.vector));
                    st.j.set_column(joint.q_offset, &col);
                }
                link = joint.parent;
            }
            st.v = Vector3::zeros();
            for (c, v) in qd.iter().enumerate() {
                st.v += st.j.column(c) * *v;
            }
            st.c = if h > 0.0 {
                (plus[k] - 2.0 * p + minus[k]) / (h * h)
            } else {
                Vector3::zeros()
            };
        }
    }

    /// The 3 x nq angular Jacobian of `link` (world-frame angular velocity per joint velocity).
    pub fn angular_jacobian(&mut self, q: &[f64], link: usize, j: &mut DMatrix<f64>) {
        self.update(q);
        for axis in 0..3 {
            self.fk.clear_gradients(&self.model);
            self.fk.add_gradient(
                link,
                LinkGradient {
                    linear: Vector3::zeros(),
                    angular: Vector3::ith(axis, 1.0),
                },
            );
            self.fk
                .backpropagate(&self.model, &self.config, &mut self.gradient);
            for (k, g) in self.gradient[6..].iter().enumerate() {
                j[(axis, k)] = *g;
            }
        }
    }
}

/// A sphere's centre this cycle: position, velocity J qd, Jacobian (3 x nq) and curvature
/// Jd qd, computed once per cycle for every sphere ([`ArmKinematics::spheres`]) and read by the
/// maps below, so that the many distances of a sphere share one Jacobian.
#[derive(Clone, Debug)]
pub struct SphereState {
    /// Centre, world, m.
    pub p: Vector3<f64>,
    /// Velocity, m/s.
    pub v: Vector3<f64>,
    /// d p / d q.
    pub j: DMatrix<f64>,
    /// Jd qd (the centripetal part of the acceleration), m/s^2.
    pub c: Vector3<f64>,
}

/// What the sphere maps need from the context.
pub trait SphereSource {
    /// This cycle's sphere states.
    fn spheres(&self) -> &[SphereState];
}

/// x = a sphere's centre (3 coordinates): the parent of that sphere's obstacle distances.
pub struct LinkPoint {
    /// Sphere index.
    pub sphere: usize,
}

impl<C: SphereSource> TaskMap<C> for LinkPoint {
    fn dim(&self) -> usize {
        3
    }
    fn eval(&mut self, ctx: &C, _: &[f64], x: &mut [f64]) {
        x.copy_from_slice(ctx.spheres()[self.sphere].p.as_slice());
    }
    fn jacobian(&mut self, ctx: &C, _: &[f64], x: &mut [f64], j: &mut DMatrix<f64>) {
        let s = &ctx.spheres()[self.sphere];
        x.copy_from_slice(s.p.as_slice());
        j.copy_from(&s.j);
    }
    fn curvature(&mut self, ctx: &C, _: &[f64], _: &[f64], out: &mut [f64]) {
        out.copy_from_slice(ctx.spheres()[self.sphere].c.as_slice());
    }
}

/// x = distance from a sphere of `radius` centred at the parent's point to an obstacle's surface.
pub struct ObstacleDistance {
    /// Sphere radius, m.
    pub radius: f64,
    /// The obstacle.
    pub obstacle: Obstacle,
}

impl<C> TaskMap<C> for ObstacleDistance {
    fn dim(&self) -> usize {
        1
    }
    fn eval(&mut self, _: &C, y: &[f64], x: &mut [f64]) {
        x[0] = self.obstacle.distance(&Vector3::new(y[0], y[1], y[2])).0 - self.radius;
    }
    fn jacobian(&mut self, _: &C, y: &[f64], x: &mut [f64], j: &mut DMatrix<f64>) {
        let (d, n) = self.obstacle.distance(&Vector3::new(y[0], y[1], y[2]));
        x[0] = d - self.radius;
        for k in 0..3 {
            j[(0, k)] = n[k];
        }
    }
    /// The second difference of the distance along the point's velocity (the trait's default,
    /// without its buffers: this runs per sphere and obstacle every cycle).
    fn curvature(&mut self, _: &C, y: &[f64], yd: &[f64], out: &mut [f64]) {
        let (p, v) = (
            Vector3::new(y[0], y[1], y[2]),
            Vector3::new(yd[0], yd[1], yd[2]),
        );
        let speed = v.norm();
        if speed < 1e-12 {
            out[0] = 0.0;
            return;
        }
        let h = 1e-4 / speed;
        let d = |q: Vector3<f64>| self.obstacle.distance(&q).0;
        out[0] = (d(p + v * h) - 2.0 * d(p) + d(p - v * h)) / (h * h);
    }
}

/// x = |p_a - p_b| - r_a - r_b: the gap between two spheres on the arm's links.
pub struct SphereGap {
    /// Sphere indices.
    pub spheres: [usize; 2],
    /// Their radii, m.
    pub radii: [f64; 2],
}

impl SphereGap {
    fn parts<'a>(
        &self,
        s: &'a [SphereState],
    ) -> (&'a SphereState, &'a SphereState, Vector3<f64>, f64) {
        let (a, b) = (&s[self.spheres[0]], &s[self.spheres[1]]);
        let d = a.p - b.p;
        let g = d.norm().max(1e-9);
        (a, b, d / g, g)
    }
}

impl<C: SphereSource> TaskMap<C> for SphereGap {
    fn dim(&self) -> usize {
        1
    }
    fn eval(&mut self, ctx: &C, _: &[f64], x: &mut [f64]) {
        let (_, _, _, g) = self.parts(ctx.spheres());
        x[0] = g - self.radii[0] - self.radii[1];
    }
    fn jacobian(&mut self, ctx: &C, _: &[f64], x: &mut [f64], j: &mut DMatrix<f64>) {
        let (a, b, n, g) = self.parts(ctx.spheres());
        x[0] = g - self.radii[0] - self.radii[1];
        for k in 0..j.ncols() {
            j[(0, k)] = n.dot(&(a.j.column(k) - b.j.column(k)));
        }
    }
    /// n . (c_a - c_b) + (|dv|^2 - (n . dv)^2) / g: the relative centripetal term and the
    /// normal turning with the pair.
    fn curvature(&mut self, ctx: &C, _: &[f64], _: &[f64], out: &mut [f64]) {
        let (a, b, n, g) = self.parts(ctx.spheres());
        let dv = a.v - b.v;
        out[0] = n.dot(&(a.c - b.c)) + (dv.norm_squared() - n.dot(&dv).powi(2)) / g;
    }
}
