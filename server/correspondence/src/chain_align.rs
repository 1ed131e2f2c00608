//! Order-preserving alignment of two chains of nodes with slack, the inner step of the
//! body-plan matcher (`limbs`): each limb against its counterpart, and two serial arms along
//! their chains.

/// One chain's nodes and a feature vector for each (1 or 2 values), then a tie key: what the
/// features leave out (the lateral offset over the body scale), which decides between joints
/// the features cannot tell apart (H1's hip roll and pitch differ only sideways).
pub(crate) type Chain = Vec<(usize, [f64; 3])>;

/// How nodes left over between two pairs pair up (see [`align`]).
#[derive(Clone, Copy)]
pub(crate) struct Interior {
    /// Farthest pairing, in slacks (1: off).
    pub slacks: f64,
    /// Gain at distance 0, as a fraction of a pair's within the slack.
    pub weight: f64,
}

/// Which ends of the two chains are pinned to each other.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Anchors {
    None,
    Last,
    Ends,
}

/// States of [`align`]'s programme: 0 no pair yet, 1 after a pair within the slack, 2 interior
/// pairs since it (the alignment may not end there).
const STATES: usize = 3;

/// Order-preserving alignment of two chains with slack: maximises the sum of (slack - feature
/// distance) over matched pairs, and only pairs closer than the slack may match, so a node
/// with no counterpart stays unmatched. The anchors force first-to-first and last-to-last.
/// Each pair comes with its margin, 1 - distance / slack clamped to [0, 1].
///
/// Nodes left over on both chains between two such pairs are a compound joint whose axes one
/// body spreads along the bone and the other does not (a shoulder yaw down the upper arm, a hip
/// yaw at mid-thigh): they pair in order when their distance is under `interior.slacks`
/// slacks, with a margin of 0. Their gain is `interior.weight` times a pair's at distance 0,
/// falling linearly to 0 at `interior.slacks` slacks, plus a floor far below any real gain:
/// with weight 0 they only fill what the pairs within the slack leave; with weight 1 three hip
/// axes at one point pair with three spread down the thigh, although two of them alone would
/// sit nearer. Before the first pair or after the last nothing bounds them (a person's toe past
/// the ankle against a robot's ankle roll), so they stay unmatched there.
pub(crate) fn align(
    a: &Chain,
    b: &Chain,
    slack: f64,
    interior: Interior,
    anchors: Anchors,
) -> Vec<(usize, usize, f64)> {
    let (n, m) = (a.len(), b.len());
    if n == 0 || m == 0 {
        return Vec::new();
    }
    let dist = |i: usize, j: usize| {
        let (x, y) = (a[i].1, b[j].1);
        ((x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2)).sqrt()
    };
    // Anchors: index in a -> index in b (the last anchor only when both chains have two ends).
    let mut forced: Vec<(usize, usize)> = Vec::new();
    if anchors == Anchors::Ends {
        forced.push((0, 0));
    }
    if anchors != Anchors::None && n > 1 && m > 1 {
        forced.push((n - 1, m - 1));
    }
    let forced_a = |i: usize| forced.iter().find(|f| f.0 == i).map(|f| f.1);
    let forced_b = |j: usize| forced.iter().find(|f| f.1 == j).map(|f| f.0);
    const NONE: f64 = f64::NEG_INFINITY;
    const BONUS: f64 = 1e6;
    const TIE_KEY: f64 = 1e-7;
    const TIE_ORDER: f64 = 1e-12;
    // An interior pair's gain: above the tie-breaks, below any difference of real gains.
    const INTERIOR: f64 = 1e-5;
    let w = m + 1;
    let at = |i: usize, j: usize, s: usize| (i * w + j) * STATES + s;
    let mut v = vec![NONE; (n + 1) * w * STATES];
    // back: 0 skip a, 1 skip b, 2 match; with the state it came from.
    let mut back = vec![(0u8, 0u8); (n + 1) * w * STATES];
    v[at(0, 0, 0)] = 0.0;
    for i in 0..=n {
        for j in 0..=m {
            if i == 0 && j == 0 {
                continue;
            }
            for s in 0..STATES {
                let (mut best, mut arg) = (NONE, (0u8, 0u8));
                if i > 0 && forced_a(i - 1).is_none() && v[at(i - 1, j, s)] > best {
                    (best, arg) = (v[at(i - 1, j, s)], (0, s as u8));
                }
                if j > 0 && forced_b(j - 1).is_none() && v[at(i, j - 1, s)] > best {
                    (best, arg) = (v[at(i, j - 1, s)], (1, s as u8));
                }
                if i > 0 && j > 0 {
                    let pinned = forced_a(i - 1) == Some(j - 1);
                    let free = forced_a(i - 1).is_none() && forced_b(j - 1).is_none();
                    let d = dist(i - 1, j - 1);
                    // Joints the features cannot tell apart tie exactly (positions are rounded,
                    // so a turned copy ties the same way): the nearer tie key wins, then the
                    // more distal pair (of a cluster of co-located axes, the last), by margins
                    // far below any real feature difference.
                    let ties = -TIE_KEY * (a[i - 1].1[2] - b[j - 1].1[2]).abs()
                        + TIE_ORDER * (i + j) as f64;
                    let gain = slack - d + ties;
                    // A pair within the slack (or an anchor) reaches state 1 from any state;
                    // an interior pair reaches state 2 from a state after a pair.
                    let (ok, from): (bool, &[usize]) = if s == 1 {
                        (pinned || (free && gain > 0.0), &[0, 1, 2])
                    } else if s == 2 {
                        (free && gain <= 0.0 && d < interior.slacks * slack, &[1, 2])
                    } else {
                        (false, &[])
                    };
                    if ok {
                        let add = if s == 1 {
                            gain + if pinned { BONUS } else { 0.0 }
                        } else {
                            INTERIOR
                                + ties
                                + interior.weight * slack * (1.0 - d / (interior.slacks * slack))
                        };
                        for &f in from {
                            let prev = v[at(i - 1, j - 1, f)];
                            if prev > NONE && prev + add > best {
                                (best, arg) = (prev + add, (2, f as u8));
                            }
                        }
                    }
                }
                v[at(i, j, s)] = best;
                back[at(i, j, s)] = arg;
            }
        }
    }
    traceback(&v, &back, (a, b), slack, dist)
}

/// The pairs of [`align`]'s best alignment, read back from its tables (`v`: values, `back`: the
/// step and the state each came from), with their margins.
fn traceback(
    v: &[f64],
    back: &[(u8, u8)],
    (a, b): (&Chain, &Chain),
    slack: f64,
    dist: impl Fn(usize, usize) -> f64,
) -> Vec<(usize, usize, f64)> {
    let (n, m) = (a.len(), b.len());
    let at = |i: usize, j: usize, s: usize| (i * (m + 1) + j) * STATES + s;
    let mut s = if v[at(n, m, 1)] >= v[at(n, m, 0)] {
        1
    } else {
        0
    };
    let mut pairs = Vec::new();
    let (mut i, mut j) = (n, m);
    while i > 0 || j > 0 {
        let (step, from) = back[at(i, j, s)];
        match step {
            0 => i -= 1,
            1 => j -= 1,
            _ => {
                let margin = if s == 1 {
                    (1.0 - dist(i - 1, j - 1) / slack).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                pairs.push((a[i - 1].0, b[j - 1].0, margin));
                i -= 1;
                j -= 1;
            }
        }
        s = from as usize;
    }
    pairs.reverse();
    pairs
}
