//! Reward terms as a table, in the manner of mjlab's reward manager: each term is a small named
//! function of one step's [`StepView`]; [`TERMS`] lists them, and [`Weights`] (built once per
//! batch from `reward.weights`) sums the weighted ones. A new term is one function and one line
//! in `TERMS`. Every term's value is reported (the protocol's `terms` columns), weighted or not,
//! so that a shaping experiment can read a term before it weighs it.

use std::collections::BTreeMap;

/// What the terms read from one control step of one env.
pub struct StepView<'a> {
    /// The correspondence divergence d_C at this step, metres.
    pub d_c: f64,
    /// `reward.sigma`.
    pub sigma: f64,
    /// This step's action.
    pub action: &'a [f32],
    /// The previous step's action.
    pub previous_action: &'a [f32],
    /// The PD torques of this step, N m.
    pub torques: &'a [f64],
    /// Joint angles, radians.
    pub q: &'a [f64],
    /// Each joint's (lower, upper) limit.
    pub limits: &'a [(f64, f64)],
}

/// One reward term: its name (in `reward.weights` and the protocol) and its value.
pub struct Term {
    /// The key in `reward.weights`, and the protocol's term name.
    pub name: &'static str,
    /// The unweighted value at one step.
    pub value: fn(&StepView) -> f64,
}

impl Term {
    const fn new(name: &'static str, value: fn(&StepView) -> f64) -> Self {
        Self { name, value }
    }
}

/// Every term, in the order of the per-term reward arrays.
pub const TERMS: [Term; 5] = [
    Term::new("correspondence", |s| correspondence(s.d_c, s.sigma)),
    Term::new("alive", |_| alive()),
    Term::new("action_rate", |s| action_rate(s.action, s.previous_action)),
    Term::new("torque", |s| torque(s.torques)),
    Term::new("joint_limit", |s| joint_limit(s.q, s.limits)),
];

/// The number of terms (the width of the per-term arrays).
pub const TERM_COUNT: usize = TERMS.len();

/// The term called `name`, if there is one.
pub fn term(name: &str) -> Option<&'static Term> {
    TERMS.iter().find(|t| t.name == name)
}

/// The term names, in `TERMS` order.
pub fn names() -> impl Iterator<Item = &'static str> {
    TERMS.iter().map(|t| t.name)
}

/// `reward.weights` resolved once: one weight per term in `TERMS` order (0 for terms left out),
/// and the weighted terms' indices.
#[derive(Clone, Debug)]
pub struct Weights {
    weights: [f64; TERM_COUNT],
    weighted: Vec<usize>,
}

impl Weights {
    /// From `reward.weights` (names checked by `TaskConfig::validate`; unknown names weigh 0).
    pub fn new(by_name: &BTreeMap<String, f64>) -> Self {
        let weights = TERMS.map(|t| by_name.get(t.name).copied().unwrap_or(0.0));
        let weighted = (0..TERM_COUNT).filter(|&k| weights[k] != 0.0).collect();
        Self { weights, weighted }
    }

    /// Every term's value into `values`; returns the weighted sum.
    pub fn evaluate(&self, step: &StepView, values: &mut [f64; TERM_COUNT]) -> f64 {
        for (v, t) in values.iter_mut().zip(&TERMS) {
            *v = (t.value)(step);
        }
        self.weighted
            .iter()
            .map(|&k| self.weights[k] * values[k])
            .sum()
    }
}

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

    #[test]
    fn the_table_weighs_the_configured_terms_and_reports_every_one() {
        let (action, previous, torques) = ([1.0f32, 0.5], [0.0f32, 0.5], [3.0, -4.0]);
        let step = StepView {
            d_c: 2.0,
            sigma: 2.0,
            action: &action,
            previous_action: &previous,
            torques: &torques,
            q: &[0.95],
            limits: &[(-1.0, 1.0)],
        };
        let by_name = BTreeMap::from([
            ("correspondence".to_string(), 1.0),
            ("torque".to_string(), 0.01),
        ]);
        let mut values = [f64::NAN; TERM_COUNT];
        let r = Weights::new(&by_name).evaluate(&step, &mut values);
        let e = (-1.0f64).exp();
        assert!((r - (e - 0.25)).abs() < 1e-12, "{r}");
        // The unweighted terms are reported too, each its own function's value.
        assert_eq!(values[1], 1.0);
        assert!((values[2] + 1.0).abs() < 1e-12 && values[3] == -25.0);
        assert!((values[4] + 0.05).abs() < 1e-12);
        assert_eq!(
            names().collect::<Vec<_>>(),
            [
                "correspondence",
                "alive",
                "action_rate",
                "torque",
                "joint_limit"
            ]
        );
        assert!(term("torque").is_some() && term("speed").is_none());
    }
}
