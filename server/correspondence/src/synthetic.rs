//! Synthetic inputs for tests and benchmarks: random geometric trees with a known structure, so
//! a matcher's answer can be checked against the truth, random mutations of a text file, so
//! a parser can be fuzzed from a real file, and a box as a mesh file, so mesh collisions can be
//! checked against the primitive they stand for.

use std::ops::Range;
use std::sync::Arc;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, RngExt};

use crate::graph::{EmbodimentGraph, GraphTopology};

/// A random tree of `n` nodes named `n0, n1, ...`: node 0 at the origin, each later node hanging
/// from a random earlier one at a distance drawn from `lengths` in a random direction, its frame
/// turned by up to 0.3 rad about each axis.
pub fn random_tree(rng: &mut impl Rng, n: usize, lengths: Range<f64>) -> EmbodimentGraph {
    let mut poses = vec![Isometry3::identity()];
    let mut edges = Vec::with_capacity(n.saturating_sub(1));
    for i in 1..n {
        let parent = rng.random_range(0..i);
        let dir = Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        )
        .normalize();
        let p = poses[parent].translation.vector + dir * rng.random_range(lengths.clone());
        let r = UnitQuaternion::from_euler_angles(
            rng.random_range(-0.3..0.3),
            rng.random_range(-0.3..0.3),
            rng.random_range(-0.3..0.3),
        );
        poses.push(Isometry3::from_parts(Translation3::from(p), r));
        edges.push([parent, i]);
    }
    let names = (0..n).map(|i| format!("n{i}")).collect();
    EmbodimentGraph::new(
        Arc::new(GraphTopology::new(names, edges).expect("tree edges are valid")),
        poses,
    )
}

/// A uniformly random permutation of `0..n` (Fisher-Yates).
pub fn permutation(rng: &mut impl Rng, n: usize) -> Vec<usize> {
    let mut p: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        p.swap(i, rng.random_range(0..=i));
    }
    p
}

/// One random mutation of `text`, for fuzzing parsers: truncated, a few bytes changed, a line
/// deleted or repeated, or a number replaced by an extreme (1e308, NaN, inf, 20 digits, -1, a
/// subnormal).
pub fn mutate_text(text: &str, rng: &mut impl Rng) -> String {
    let mut bytes = text.as_bytes().to_vec();
    match rng.random_range(0..5) {
        0 => bytes.truncate(rng.random_range(0..bytes.len())),
        1 => {
            for _ in 0..rng.random_range(1..8) {
                let k = rng.random_range(0..bytes.len());
                bytes[k] = rng.random_range(0x20..0x7f);
            }
        }
        2 | 3 => {
            let lines: Vec<&str> = text.lines().collect();
            let k = rng.random_range(0..lines.len());
            let mut out: Vec<&str> = lines.clone();
            if rng.random_bool(0.5) {
                out.remove(k);
            } else {
                out.insert(k, lines[k]);
            }
            return out.join("\n");
        }
        _ => {
            // A number token replaced by an extreme.
            let extremes = [
                "1e308",
                "-1e308",
                "NaN",
                "nan",
                "inf",
                "-inf",
                "99999999999999999999",
                "-1",
                "0",
                "1e-320",
            ];
            let starts: Vec<usize> = (1..bytes.len())
                .filter(|&i| {
                    bytes[i].is_ascii_digit()
                        && !bytes[i - 1].is_ascii_digit()
                        && bytes[i - 1] != b'.'
                })
                .collect();
            if starts.is_empty() {
                return text.to_owned();
            }
            let s = starts[rng.random_range(0..starts.len())];
            let mut e = s;
            while e < bytes.len() && (bytes[e].is_ascii_digit() || b".eE-+".contains(&bytes[e])) {
                e += 1;
            }
            let rep = extremes[rng.random_range(0..extremes.len())].as_bytes();
            bytes.splice(s..e, rep.iter().copied());
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

/// Runs `parse` on `cases` mutations of `text` drawn with `rng` ([`mutate_text`]) and returns how many it
/// refused. Panics (for a test to fail) if a case panics, takes over 2 s, or is refused with an
/// empty message; `check` inspects what it accepted.
pub fn fuzz_parser<T>(
    name: &str,
    text: &str,
    rng: &mut impl Rng,
    cases: usize,
    parse: impl Fn(&str) -> Result<T, String>,
    check: impl Fn(&T),
) -> usize {
    use std::panic::{AssertUnwindSafe, catch_unwind};
    use std::time::{Duration, Instant};
    let mut refused = 0;
    for case in 0..cases {
        let input = mutate_text(text, rng);
        let start = Instant::now();
        let out = catch_unwind(AssertUnwindSafe(|| parse(&input)));
        assert!(
            start.elapsed() < Duration::from_secs(2),
            "{name} case {case}: {:?} to parse",
            start.elapsed()
        );
        match out {
            Err(_) => panic!("{name} case {case}: the parser panicked"),
            Ok(Ok(v)) => check(&v),
            Ok(Err(message)) => {
                assert!(!message.is_empty(), "{name} case {case}: an empty error");
                refused += 1;
            }
        }
    }
    refused
}

/// An ASCII STL of a box of `size` (m) centred at the origin: 12 triangles.
pub fn box_stl(size: [f64; 3]) -> String {
    let h = size.map(|s| s / 2.0);
    let corner = |i: usize| [0, 1, 2].map(|k| if (i >> k) & 1 == 0 { -h[k] } else { h[k] });
    let faces = [
        [0, 1, 3, 2],
        [4, 6, 7, 5],
        [0, 4, 5, 1],
        [2, 3, 7, 6],
        [0, 2, 6, 4],
        [1, 5, 7, 3],
    ];
    let mut s = String::from("solid box\n");
    for q in faces {
        for tri in [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] {
            s.push_str("facet normal 0 0 0\nouter loop\n");
            for i in tri {
                let p = corner(i);
                s.push_str(&format!("vertex {} {} {}\n", p[0], p[1], p[2]));
            }
            s.push_str("endloop\nendfacet\n");
        }
    }
    s + "endsolid box\n"
}
