//! Rectangular linear assignment (rows <= columns): every row gets a distinct column.
//!
//! Shortest augmenting paths with dual variables (Crouse 2016, the algorithm behind SciPy's
//! `linear_sum_assignment` and the `lsap` crate). Ours keeps its buffers between calls: IPFP solves
//! many small assignments per match, and allocation-free solves are several times faster there.

/// Reusable workspace for [`LinearAssignment::maximize`].
#[derive(Clone, Debug, Default)]
pub struct LinearAssignment {
    u: Vec<f64>,
    v: Vec<f64>,
    shortest: Vec<f64>,
    path: Vec<usize>,
    row4col: Vec<usize>,
    remaining: Vec<usize>,
    visited_rows: Vec<bool>,
    visited_cols: Vec<bool>,
}

const NONE: usize = usize::MAX;

impl LinearAssignment {
    /// Assigns each of `nr` rows a distinct one of `nc >= nr` columns, maximising the summed
    /// `score[r * nc + c]` (row-major). Writes the column of each row into `col4row`.
    /// Scores must be finite.
    pub fn maximize(&mut self, score: &[f64], nr: usize, nc: usize, col4row: &mut [usize]) {
        assert!(nr <= nc, "rows ({nr}) must not outnumber columns ({nc})");
        assert_eq!(score.len(), nr * nc);
        assert_eq!(col4row.len(), nr);
        self.u.clear();
        self.u.resize(nr, 0.0);
        self.v.clear();
        self.v.resize(nc, 0.0);
        self.shortest.resize(nc, 0.0);
        self.path.resize(nc, NONE);
        self.row4col.clear();
        self.row4col.resize(nc, NONE);
        self.remaining.resize(nc, 0);
        self.visited_rows.resize(nr, false);
        self.visited_cols.resize(nc, false);
        col4row.iter_mut().for_each(|c| *c = NONE);
        // cost = -score: minimise. Start from the dual-feasible u_i = min_j cost_ij (v = 0) and give
        // each row its cheapest column when no earlier row took it: those pairs are tight, so the
        // augmenting phase below only has to place the rows that collided. IPFP's gradients are
        // peaked, so most rows are placed here.
        for r in 0..nr {
            let row = &score[r * nc..(r + 1) * nc];
            let (best, value) =
                row.iter()
                    .enumerate()
                    .fold(
                        (0, f64::NEG_INFINITY),
                        |acc, (c, &v)| if v > acc.1 { (c, v) } else { acc },
                    );
            self.u[r] = -value;
            if self.row4col[best] == NONE {
                self.row4col[best] = r;
                col4row[r] = best;
            }
        }
        for cur_row in 0..nr {
            if col4row[cur_row] != NONE {
                continue;
            }
            self.shortest.iter_mut().for_each(|s| *s = f64::INFINITY);
            self.visited_rows.iter_mut().for_each(|s| *s = false);
            self.visited_cols.iter_mut().for_each(|s| *s = false);
            for (k, r) in self.remaining.iter_mut().enumerate() {
                *r = nc - 1 - k;
            }
            let mut num_remaining = nc;
            let mut min_val = 0.0;
            let mut i = cur_row;
            let sink = loop {
                self.visited_rows[i] = true;
                let mut lowest = f64::INFINITY;
                let mut index = NONE;
                let ui = self.u[i];
                let row = &score[i * nc..(i + 1) * nc];
                for it in 0..num_remaining {
                    let j = self.remaining[it];
                    let r = min_val - row[j] - ui - self.v[j];
                    if r < self.shortest[j] {
                        self.path[j] = i;
                        self.shortest[j] = r;
                    }
                    let s = self.shortest[j];
                    if s < lowest || (s == lowest && self.row4col[j] == NONE) {
                        lowest = s;
                        index = it;
                    }
                }
                min_val = lowest;
                let j = self.remaining[index];
                self.visited_cols[j] = true;
                num_remaining -= 1;
                self.remaining[index] = self.remaining[num_remaining];
                if self.row4col[j] == NONE {
                    break j;
                }
                i = self.row4col[j];
            };
            self.u[cur_row] += min_val;
            for r in 0..nr {
                if self.visited_rows[r] && r != cur_row {
                    self.u[r] += min_val - self.shortest[col4row[r]];
                }
            }
            for c in 0..nc {
                if self.visited_cols[c] {
                    self.v[c] -= min_val - self.shortest[c];
                }
            }
            let mut j = sink;
            loop {
                let r = self.path[j];
                self.row4col[j] = r;
                std::mem::swap(&mut col4row[r], &mut j);
                if r == cur_row {
                    break;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute(score: &[f64], nr: usize, nc: usize) -> f64 {
        fn rec(score: &[f64], nr: usize, nc: usize, r: usize, used: &mut Vec<bool>) -> f64 {
            if r == nr {
                return 0.0;
            }
            let mut best = f64::NEG_INFINITY;
            for c in 0..nc {
                if !used[c] {
                    used[c] = true;
                    best = best.max(score[r * nc + c] + rec(score, nr, nc, r + 1, used));
                    used[c] = false;
                }
            }
            best
        }
        rec(score, nr, nc, 0, &mut vec![false; nc])
    }

    #[test]
    fn matches_brute_force_on_random_rectangles() {
        let mut lap = LinearAssignment::default();
        let mut state = 12345u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64) / ((1u64 << 53) as f64)
        };
        for nr in 1..=5 {
            for nc in nr..=7 {
                for _ in 0..20 {
                    let score: Vec<f64> = (0..nr * nc).map(|_| next() * 2.0 - 0.5).collect();
                    let mut cols = vec![0; nr];
                    lap.maximize(&score, nr, nc, &mut cols);
                    let mut seen = cols.clone();
                    seen.sort();
                    seen.dedup();
                    assert_eq!(seen.len(), nr, "columns must be distinct");
                    let got: f64 = cols
                        .iter()
                        .enumerate()
                        .map(|(r, &c)| score[r * nc + c])
                        .sum();
                    assert!((got - brute(&score, nr, nc)).abs() < 1e-9, "{nr}x{nc}");
                }
            }
        }
    }
}
