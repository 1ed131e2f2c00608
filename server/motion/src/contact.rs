//! Contact-aware retargeting: where the person's foot is planted (the quality report's rule,
//! [`crate::quality::planted_frames`]), the robot's foot on that side is held on the ground in
//! the per-frame objective: its lowest point at the ground's height (no float, no sinking), its
//! sole level, and where it touched down kept until it lifts (no skate). A foot in the air is
//! only kept out of the ground. The pelvis then follows from the feet, not from the person's
//! scaled height. Weights are `[retarget]` keys (`ground_weight`, `level_weight`,
//! `plant_weight`; 0 turns a term off).
//!
//! The terms read the robot's collision shapes (primitives, and meshes' hulls through
//! [`Shapes::with_meshes`]); their gradients go through the same reverse pass as d_C's.

use std::sync::Arc;

use kinecorr_correspondence::kinematics::LinkGradient;
use kinecorr_correspondence::{Configuration, ForwardKinematics, KinematicModel};
use nalgebra::{Vector2, Vector3};

use crate::plausibility::Shapes;
use crate::quality::RobotFeet;

/// What the contact terms need of a clip and a robot: which frames each foot is planted in, the
/// robot's foot links and shapes, and each foot's sole normal.
pub struct FootContacts {
    /// Per side, per frame of the clip at the retargeting rate: the person's foot planted.
    planted: [Vec<bool>; 2],
    feet: RobotFeet,
    shapes: Arc<Shapes>,
    /// Per side: the foot link that is lowest at the robot's rest pose, and the world's up axis
    /// in its frame there (the sole's normal, whatever the link's axes).
    sole: [Option<(usize, Vector3<f64>)>; 2],
}

/// The terms' weights (`[retarget]`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct ContactWeights {
    pub ground: f64,
    pub level: f64,
    pub plant: f64,
}

impl FootContacts {
    /// Contacts for `model` at rest `rest`: `planted` per side and frame, `feet` the foot links
    /// per side (empty sides are left out), `shapes` the robot's collision shapes.
    pub fn new(
        model: &KinematicModel,
        rest: &Configuration,
        planted: [Vec<bool>; 2],
        feet: RobotFeet,
        shapes: Arc<Shapes>,
    ) -> Self {
        let mut fk = ForwardKinematics::new(model);
        fk.update(model, rest);
        let sole = feet.each_ref().map(|links| {
            links
                .iter()
                .map(|&l| (l, shapes.lowest(l, &fk.link_poses[l])))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(l, _)| (l, fk.link_poses[l].rotation.inverse() * Vector3::z()))
        });
        Self {
            planted,
            feet,
            shapes,
            sole,
        }
    }

    /// Frames covered.
    pub fn len(&self) -> usize {
        self.planted[0].len().max(self.planted[1].len())
    }

    /// Whether no frame is covered.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether side `side`'s foot is planted in frame `k` (false past the clip).
    pub(crate) fn planted(&self, side: usize, k: usize) -> bool {
        self.planted[side].get(k).copied().unwrap_or(false)
    }

    /// How firmly side `side`'s foot is held in frame `k`, in (0, 1] when planted: the terms
    /// come in and go out over `RAMP` frames at touchdown and lift-off, so the foot is not
    /// snapped onto the ground in one frame (a joint-speed spike) nor let go in one.
    fn hold(&self, side: usize, k: usize) -> f64 {
        if !self.planted(side, k) {
            return 0.0;
        }
        let track = &self.planted[side];
        let since = (0..=k).rev().take_while(|&i| track[i]).count();
        let until = (k..track.len()).take_while(|&i| track[i]).count();
        (since.min(until) as f64 / RAMP as f64).min(1.0)
    }

    /// Where each foot's links' mean origin lies at `c`, horizontally (a touchdown's anchor).
    pub(crate) fn anchors(
        &self,
        fk: &mut ForwardKinematics,
        model: &KinematicModel,
        c: &Configuration,
    ) -> [Option<Vector2<f64>>; 2] {
        fk.update(model, c);
        [0, 1].map(|side| self.mean_origin(fk, side))
    }

    /// The mean horizontal origin of side `side`'s foot links (`fk` updated), None without any.
    fn mean_origin(&self, fk: &ForwardKinematics, side: usize) -> Option<Vector2<f64>> {
        let links = &self.feet[side];
        (!links.is_empty()).then(|| {
            links
                .iter()
                .map(|&l| fk.link_poses[l].translation.vector.xy())
                .sum::<Vector2<f64>>()
                / links.len() as f64
        })
    }

    /// The contact terms of frame `k` at `c`, their gradient added into `gradient` (the layout
    /// of [`ForwardKinematics::backpropagate`]; `scratch` is its buffer): a planted foot's
    /// lowest point to the ground, its sole level and, once `anchors` holds where it touched
    /// down, kept there; a foot in the air out of the ground. The lowest point is a point of the
    /// foot's shapes (a corner, a hull vertex) and moves with the link, so its height's gradient
    /// is that of a point fixed on the link. `fk` must hold the link poses at `c` (d_C's pass
    /// has just computed them); its gradients are cleared and used here.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn cost_and_gradient(
        &self,
        fk: &mut ForwardKinematics,
        model: &KinematicModel,
        c: &Configuration,
        k: usize,
        anchors: &[Option<Vector2<f64>>; 2],
        w: ContactWeights,
        (gradient, scratch): (&mut [f64], &mut [f64]),
    ) -> f64 {
        fk.clear_gradients(model);
        let mut f = 0.0;
        for side in 0..2 {
            let Some((low, p)) = self.feet[side]
                .iter()
                .map(|&l| (l, self.shapes.lowest_point(l, &fk.link_poses[l])))
                .min_by(|a, b| a.1.z.total_cmp(&b.1.z))
            else {
                continue;
            };
            let hold = self.hold(side, k);
            // On the ground when held, out of it always.
            let mut dz = 2.0 * w.ground * hold * p.z;
            f += w.ground * hold * p.z * p.z;
            if p.z < 0.0 {
                f += (1.0 - hold) * w.ground * p.z * p.z;
                dz += 2.0 * (1.0 - hold) * w.ground * p.z;
            }
            let up = Vector3::new(0.0, 0.0, dz);
            let arm = p - fk.link_poses[low].translation.vector;
            fk.add_gradient(
                low,
                LinkGradient {
                    linear: up,
                    angular: arm.cross(&up),
                },
            );
            if hold == 0.0 {
                continue;
            }
            // Level: a world rotation w moves the sole normal u by w x u.
            if let Some((l, n)) = self.sole[side] {
                let u = fk.link_poses[l].rotation * n;
                let pu = Vector3::new(u.x, u.y, 0.0);
                f += w.level * hold * pu.norm_squared();
                fk.add_gradient(
                    l,
                    LinkGradient {
                        linear: Vector3::zeros(),
                        angular: u.cross(&pu) * (2.0 * w.level * hold),
                    },
                );
            }
            // Kept where it touched down.
            if let (Some(a), Some(at)) = (anchors[side], self.mean_origin(fk, side)) {
                let d = at - a;
                f += w.plant * hold * d.norm_squared();
                let g = Vector3::new(d.x, d.y, 0.0)
                    * (2.0 * w.plant * hold / self.feet[side].len() as f64);
                for &l in &self.feet[side] {
                    fk.add_gradient(
                        l,
                        LinkGradient {
                            linear: g,
                            angular: Vector3::zeros(),
                        },
                    );
                }
            }
        }
        fk.backpropagate(model, c, scratch);
        for (g, s) in gradient.iter_mut().zip(scratch.iter()) {
            *g += s;
        }
        f
    }
}

/// Frames over which a foot's contact terms come in after touchdown and go out before lift-off.
const RAMP: usize = 3;
