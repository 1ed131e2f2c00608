//! Reward terms: each a small named function; the task weighs them with `reward.weights` and
//! reports every term's value separately.

/// Term names, in the order of the per-term reward arrays.
pub const TERMS: [&str; 5] = [
    "correspondence",
    "alive",
    "action_rate",
    "torque",
    "joint_limit",
];

/// The paper's reward: exp(-d_C / sigma), in (0, 1].
pub fn correspondence(d_c: f64, sigma: f64) -> f64 {
    (-d_c / sigma).exp()
}

/// 1 for every step alive.
pub fn alive() -> f64 {
    1.0
}

/// -sum (a - a_prev)^2 over joints.
pub fn action_rate(action: &[f32], previous: &[f32]) -> f64 {
    -action
        .iter()
        .zip(previous)
        .map(|(a, b)| ((a - b) as f64).powi(2))
        .sum::<f64>()
}

/// -sum tau^2 over joints, (N m)^2.
pub fn torque(torques: &[f64]) -> f64 {
    -torques.iter().map(|t| t * t).sum::<f64>()
}

/// -sum over joints of how far each is past 90% of its half range from the middle, radians.
pub fn joint_limit(q: &[f64], limits: &[(f64, f64)]) -> f64 {
    -q.iter()
        .zip(limits)
        .filter(|(_, (lo, hi))| lo.is_finite() && hi.is_finite())
        .map(|(q, (lo, hi))| ((q - 0.5 * (lo + hi)).abs() - 0.45 * (hi - lo)).max(0.0))
        .sum::<f64>()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn terms_on_hand_built_states() {
        assert_eq!(correspondence(0.0, 2.0), 1.0);
        assert!((correspondence(2.0, 2.0) - (-1.0f64).exp()).abs() < 1e-15);
        assert_eq!(alive(), 1.0);
        assert!((action_rate(&[1.0, 0.5], &[0.0, 0.5]) + 1.0).abs() < 1e-12);
        assert_eq!(torque(&[3.0, -4.0]), -25.0);
        // Range [-1, 1]: 90% band ends at +-0.9.
        assert_eq!(joint_limit(&[0.5], &[(-1.0, 1.0)]), 0.0);
        assert!((joint_limit(&[0.95], &[(-1.0, 1.0)]) + 0.05).abs() < 1e-12);
        assert_eq!(
            joint_limit(&[100.0], &[(f64::NEG_INFINITY, f64::INFINITY)]),
            0.0
        );
    }
}
