//! The node distance d^v on SE(3) and its gradient.

use nalgebra::{Isometry3, Vector3};
use serde::{Deserialize, Serialize};

/// Weights of d^v(T1, T2) = translation_weight * |p1 - p2| + rotation_weight * angle(R1^T R2).
///
/// The rotation weight converts radians into metres; joint frames of different embodiments follow
/// different conventions, so by default rotation counts for little.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PoseMetric {
    /// Weight of the Euclidean distance of the frame origins (dimensionless). Default 1.0.
    pub translation_weight: f64,
    /// Metres per radian of the geodesic rotation angle. Default 0.1.
    pub rotation_weight: f64,
    /// delta of a pseudo-Huber smoothing of both terms: each |x| becomes sqrt(x^2 + delta^2) -
    /// delta (m, and rad for the angle), smooth at zero, so a gradient vanishes at its target
    /// (what a controller pulling along it needs; the correspondence RMP uses it). Default 0:
    /// the paper's distance, exactly.
    pub smoothing: f64,
}

impl Default for PoseMetric {
    fn default() -> Self {
        Self {
            translation_weight: 1.0,
            rotation_weight: 0.1,
            smoothing: 0.0,
        }
    }
}

/// Gradient of d^v with respect to a world-frame perturbation of the second pose:
/// translation `p2 + dp` and rotation `exp(dw) R2`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PoseGradient {
    /// d d^v / d p2 (world frame).
    pub linear: Vector3<f64>,
    /// d d^v / d w2 (world frame, left perturbation).
    pub angular: Vector3<f64>,
}

impl PoseMetric {
    /// d^v(a, b).
    #[inline]
    pub fn distance(&self, a: &Isometry3<f64>, b: &Isometry3<f64>) -> f64 {
        let t = self.smooth((b.translation.vector - a.translation.vector).norm());
        if self.rotation_weight == 0.0 {
            return self.translation_weight * t;
        }
        self.translation_weight * t + self.rotation_weight * self.smooth(rotation_angle(a, b))
    }

    /// |x| under the smoothing (x >= 0).
    #[inline]
    fn smooth(&self, x: f64) -> f64 {
        if self.smoothing == 0.0 {
            x
        } else {
            (x * x + self.smoothing * self.smoothing).sqrt() - self.smoothing
        }
    }
    /// d smooth(x) / dx, divided by x (the factor a direction of length x is scaled by).
    #[inline]
    fn slope_over_x(&self, x: f64) -> f64 {
        if self.smoothing == 0.0 {
            1.0 / x
        } else {
            1.0 / (x * x + self.smoothing * self.smoothing).sqrt()
        }
    }

    /// d^v(a, b) and its gradient with respect to b. At coincident points the translation term
    /// uses the zero subgradient; likewise the rotation term at equal orientations.
    pub fn distance_and_gradient(
        &self,
        a: &Isometry3<f64>,
        b: &Isometry3<f64>,
    ) -> (f64, PoseGradient) {
        let dp = b.translation.vector - a.translation.vector;
        let t = dp.norm();
        let mut grad = PoseGradient::default();
        if t > 0.0 {
            grad.linear = dp * (self.translation_weight * self.slope_over_x(t));
        }
        let mut d = self.translation_weight * self.smooth(t);
        if self.rotation_weight != 0.0 && a.rotation != b.rotation {
            // rel = R1^T R2 = exp(theta u); d theta / d w2 = R1 u (= R2 u).
            let rel = a.rotation.inverse() * b.rotation;
            let q = rel.quaternion();
            let (w, v) = if q.w < 0.0 {
                (-q.w, -q.imag())
            } else {
                (q.w, q.imag())
            };
            let s = v.norm();
            let theta = 2.0 * s.atan2(w);
            d += self.rotation_weight * self.smooth(theta);
            if s > 1e-12 {
                let slope = if self.smoothing == 0.0 {
                    1.0
                } else {
                    theta * self.slope_over_x(theta)
                };
                grad.angular = a.rotation * (v / s) * (self.rotation_weight * slope);
            }
        }
        (d, grad)
    }
}

/// Geodesic angle of R1^T R2 in [0, pi], accurate near zero (atan2 rather than acos).
#[inline]
pub fn rotation_angle(a: &Isometry3<f64>, b: &Isometry3<f64>) -> f64 {
    if a.rotation == b.rotation {
        return 0.0; // exactly, not up to the rounding of R1^T R2
    }
    let rel = a.rotation.inverse() * b.rotation;
    let q = rel.quaternion();
    2.0 * q.imag().norm().atan2(q.w.abs())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};

    #[test]
    fn distance_is_zero_on_equal_poses_and_symmetric() {
        let m = PoseMetric {
            translation_weight: 2.0,
            rotation_weight: 0.5,
            ..Default::default()
        };
        let a = Isometry3::from_parts(
            Translation3::new(0.1, 0.2, 0.3),
            UnitQuaternion::from_euler_angles(0.1, 0.2, 0.3),
        );
        let b = Isometry3::from_parts(
            Translation3::new(0.4, -0.2, 0.3),
            UnitQuaternion::from_euler_angles(-0.3, 0.2, 1.0),
        );
        assert_eq!(m.distance(&a, &a), 0.0);
        assert!((m.distance(&a, &b) - m.distance(&b, &a)).abs() < 1e-12);
        let expected = 2.0 * 0.5 + 0.5 * a.rotation.angle_to(&b.rotation);
        assert!((m.distance(&a, &b) - expected).abs() < 1e-12);
    }

    #[test]
    fn gradient_matches_finite_differences() {
        for smoothing in [0.0, 0.05] {
            gradient_matches_finite_differences_with(smoothing);
        }
    }

    fn gradient_matches_finite_differences_with(smoothing: f64) {
        let m = PoseMetric {
            translation_weight: 1.5,
            rotation_weight: 0.7,
            smoothing,
        };
        let a = Isometry3::from_parts(
            Translation3::new(0.1, 0.2, 0.3),
            UnitQuaternion::from_euler_angles(0.1, 0.2, 0.3),
        );
        let b = Isometry3::from_parts(
            Translation3::new(0.4, -0.2, 0.5),
            UnitQuaternion::from_euler_angles(-0.3, 0.2, 1.0),
        );
        let (_, g) = m.distance_and_gradient(&a, &b);
        let h = 1e-6;
        for k in 0..3 {
            let mut e = Vector3::zeros();
            e[k] = h;
            let shift = |s: f64| {
                Isometry3::from_parts(Translation3::from(b.translation.vector + e * s), b.rotation)
            };
            let fd = (m.distance(&a, &shift(1.0)) - m.distance(&a, &shift(-1.0))) / (2.0 * h);
            assert!(
                (fd - g.linear[k]).abs() < 1e-6,
                "linear {k}: {fd} vs {}",
                g.linear[k]
            );
            let turn = |s: f64| {
                Isometry3::from_parts(
                    b.translation,
                    UnitQuaternion::from_scaled_axis(e * s) * b.rotation,
                )
            };
            let fd = (m.distance(&a, &turn(1.0)) - m.distance(&a, &turn(-1.0))) / (2.0 * h);
            assert!(
                (fd - g.angular[k]).abs() < 1e-6,
                "angular {k}: {fd} vs {}",
                g.angular[k]
            );
        }
    }
}
