//! Generates the matching benchmark's instances, times Kinecorr's `Matcher::solve` on each
//! (graphs in, X* and d_C out, affinity construction included) and writes everything as JSON for `compare.py`, which runs
//! pygmtools on the very same graphs in the same run.
//!
//! Families: random geometric trees (20 to 24 nodes) against a permuted copy with 2, 5 or 10 cm
//! of jitter and up to three leaves removed; and the project's 24-node human skeleton against
//! the 20-node H1, both at random small joint angles around rest and the human randomly scaled.

use kinecorr_config::TomlConfig;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use kinecorr_correspondence::{
    Affinity, CorrespondenceConfig, Embodiment, EmbodimentGraph, GraphTopology, KinematicModel,
    Matcher, Method, synthetic,
};
use nalgebra::{Isometry3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use serde::Serialize;

#[derive(Serialize)]
struct GraphJson {
    positions: Vec<[f64; 3]>,
    /// w, x, y, z
    quaternions: Vec<[f64; 4]>,
    degrees: Vec<u32>,
    edges: Vec<[usize; 2]>,
}

#[derive(Serialize)]
struct InstanceJson {
    family: String,
    g1: GraphJson,
    g2: GraphJson,
    /// Kinecorr's X*: column of each graph-1 node, or -1.
    assignment: Vec<i64>,
    objective: f64,
    /// Median seconds per solve (affinity construction included).
    seconds: f64,
    /// Median seconds of the affinity construction alone.
    affinity_seconds: f64,
    /// IPFP iterations over all starts.
    iterations: usize,
    /// The known answer for tree families (graph-1 node -> graph-2 node, -1 if removed).
    truth: Option<Vec<i64>>,
    /// The general matcher (`method = "tree"`) on the same pair: its X* and median seconds.
    general_assignment: Vec<i64>,
    general_seconds: f64,
}

#[derive(Serialize)]
struct Output {
    config: CorrespondenceConfig,
    instances: Vec<InstanceJson>,
    /// The general matcher on larger pairs (a random tree against its jittered copy).
    large: Vec<LargeJson>,
}

#[derive(Serialize)]
struct LargeJson {
    nodes: usize,
    /// Median seconds graphs to X* (d_C and the QAP objective reported included).
    seconds: f64,
    /// Fraction of the kept nodes matched to their own copy.
    accuracy: f64,
}

fn to_json(g: &EmbodimentGraph) -> GraphJson {
    GraphJson {
        positions: g
            .poses
            .iter()
            .map(|p| p.translation.vector.into())
            .collect(),
        quaternions: g
            .poses
            .iter()
            .map(|p| {
                let q = p.rotation.quaternion();
                [q.w, q.i, q.j, q.k]
            })
            .collect(),
        degrees: g.topology.degrees.clone(),
        edges: g.topology.edges.clone(),
    }
}

fn graph(
    names: Vec<String>,
    edges: Vec<[usize; 2]>,
    poses: Vec<Isometry3<f64>>,
) -> EmbodimentGraph {
    EmbodimentGraph::new(
        Arc::new(GraphTopology::new(names, edges).expect("valid edges")),
        poses,
    )
}

/// A jittered, permuted copy of `g` without up to `drop` leaves; returns it and the truth map.
fn partner(
    rng: &mut Pcg64,
    g: &EmbodimentGraph,
    jitter: f64,
    drop: usize,
) -> (EmbodimentGraph, Vec<i64>) {
    let n = g.len();
    let mut keep = vec![true; n];
    let mut dropped = 0;
    while dropped < drop {
        let i = rng.random_range(1..n);
        let degree = g
            .topology
            .edges
            .iter()
            .filter(|e| (e[0] == i || e[1] == i) && keep[e[0]] && keep[e[1]])
            .count();
        if keep[i] && degree == 1 {
            keep[i] = false;
            dropped += 1;
        }
    }
    let kept: Vec<usize> = (0..n).filter(|&i| keep[i]).collect();
    let mut perm = synthetic::permutation(rng, kept.len());
    // The root stays node 0, as a description's root link does (the tree matcher roots there).
    let at = perm.iter().position(|&p| p == 0).expect("a permutation");
    perm.swap(0, at);
    let mut truth = vec![-1i64; n];
    let mut poses = vec![Isometry3::identity(); kept.len()];
    for (k, &i) in kept.iter().enumerate() {
        truth[i] = perm[k] as i64;
        let mut p = g.poses[i];
        p.translation.vector += Vector3::new(
            rng.random_range(-jitter..jitter),
            rng.random_range(-jitter..jitter),
            rng.random_range(-jitter..jitter),
        );
        poses[perm[k]] = p;
    }
    let edges = g
        .topology
        .edges
        .iter()
        .filter(|e| keep[e[0]] && keep[e[1]])
        .map(|e| [truth[e[0]] as usize, truth[e[1]] as usize])
        .collect();
    (
        graph(
            (0..kept.len()).map(|i| format!("m{i}")).collect(),
            edges,
            poses,
        ),
        truth,
    )
}

/// The embodiment's graph at small random joint angles (and an overall scale).
fn perturbed(rng: &mut Pcg64, e: &Embodiment, amplitude: f64, scale: f64) -> EmbodimentGraph {
    let mut c = e.model().zero_configuration();
    for q in c.q.iter_mut() {
        *q = rng.random_range(-amplitude..amplitude);
    }
    let mut g = e.graph(&c).expect("configuration fits");
    for p in g.poses.iter_mut() {
        p.translation.vector *= scale;
    }
    g
}

struct Timed {
    assignment: Vec<i64>,
    objective: f64,
    seconds: f64,
    affinity_seconds: f64,
    iterations: usize,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn time_solve(
    cfg: &CorrespondenceConfig,
    g1: &EmbodimentGraph,
    g2: &EmbodimentGraph,
    reps: usize,
) -> Timed {
    let affinity_seconds = median(
        (0..reps)
            .map(|_| {
                let t0 = Instant::now();
                std::hint::black_box(Affinity::new(g1, g2, &cfg.affinity, &cfg.distance));
                t0.elapsed().as_secs_f64()
            })
            .collect(),
    );
    let mut matcher = Matcher::new(cfg.clone());
    let mut times = Vec::with_capacity(reps);
    let mut last = None;
    for _ in 0..reps {
        let t0 = Instant::now();
        let r = matcher.solve(g1, g2).expect("benchmark graphs are trees");
        times.push(t0.elapsed().as_secs_f64());
        last = Some(r);
    }
    let r = last.expect("at least one rep");
    let mut assignment = vec![-1i64; g1.len()];
    for &(i, a) in &r.correspondence.pairs {
        assignment[i] = a as i64;
    }
    Timed {
        assignment,
        objective: r.objective,
        seconds: median(times),
        affinity_seconds,
        iterations: r.iterations,
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let out: PathBuf = args.next().unwrap_or_else(|| "match.json".into()).into();
    let per_family: usize = args
        .next()
        .map(|s| s.parse().expect("instances per family"))
        .unwrap_or(100);
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let cfg_path = args
        .next()
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("configs/correspondence.toml"));
    let mut cfg = CorrespondenceConfig::from_file(&cfg_path).unwrap_or_else(|e| panic!("{e}"));
    // This benchmark compares the QAP solver with pygmtools on the same K; the default `limbs`
    // method is timed on the skeleton pairs alone, beside it.
    let limbs_cfg = CorrespondenceConfig {
        method: Method::Limbs,
        ..cfg.clone()
    };
    let general_cfg = CorrespondenceConfig {
        method: Method::Tree,
        ..cfg.clone()
    };
    cfg.method = Method::Qap;
    let mut limbs_times = Vec::new();
    let load = |f: &str| {
        Embodiment::new(
            KinematicModel::from_urdf_file(root.join("configs/robots").join(f))
                .expect("description"),
            &cfg.graph,
        )
        .expect("graph")
    };
    let (human, h1) = (load("human24.urdf"), load("h1.urdf"));
    let mut instances = Vec::new();
    let mut rng = Pcg64::seed_from_u64(20261214);
    for (family, jitter) in [
        ("tree_2cm", 0.02),
        ("tree_5cm", 0.05),
        ("tree_10cm", 0.10),
        ("skeleton_h1", 0.0),
    ] {
        for _ in 0..per_family {
            let (g1, g2, truth) = if family == "skeleton_h1" {
                let scale = rng.random_range(0.9..1.1);
                (
                    perturbed(&mut rng, &human, 0.15, scale),
                    perturbed(&mut rng, &h1, 0.15, 1.0),
                    None,
                )
            } else {
                let n = rng.random_range(20..=24);
                let g = synthetic::random_tree(&mut rng, n, 0.1..0.4);
                let drop = rng.random_range(0..=3);
                let (h, truth) = partner(&mut rng, &g, jitter, drop);
                (g, h, Some(truth))
            };
            let t = time_solve(&cfg, &g1, &g2, 101);
            let general = time_solve(&general_cfg, &g1, &g2, 101);
            if family == "skeleton_h1" {
                let alone = median(
                    (0..101)
                        .map(|_| {
                            let t0 = Instant::now();
                            std::hint::black_box(
                                kinecorr_correspondence::limbs::match_limbs(
                                    &g1,
                                    &g2,
                                    &limbs_cfg.limbs,
                                )
                                .ok(),
                            );
                            t0.elapsed().as_secs_f64()
                        })
                        .collect(),
                );
                limbs_times.push((alone, time_solve(&limbs_cfg, &g1, &g2, 101).seconds));
            }
            instances.push(InstanceJson {
                family: family.into(),
                g1: to_json(&g1),
                g2: to_json(&g2),
                assignment: t.assignment,
                objective: t.objective,
                seconds: t.seconds,
                affinity_seconds: t.affinity_seconds,
                iterations: t.iterations,
                truth,
                general_assignment: general.assignment,
                general_seconds: general.seconds,
            });
        }
    }
    let mut large = Vec::new();
    for nodes in [50, 100, 150, 200] {
        let g = synthetic::random_tree(&mut rng, nodes, 0.05..0.2);
        let (h, truth) = partner(&mut rng, &g, 0.01, 0);
        let t = time_solve(&general_cfg, &g, &h, 21);
        let right = (0..nodes).filter(|&i| t.assignment[i] == truth[i]).count();
        eprintln!(
            "general matcher, {nodes}-node pair: median {:.2} ms, {right}/{nodes} nodes matched to their copy",
            1e3 * t.seconds
        );
        large.push(LargeJson {
            nodes,
            seconds: t.seconds,
            accuracy: right as f64 / nodes as f64,
        });
    }
    let text = serde_json::to_string(&Output {
        config: cfg,
        instances,
        large,
    })
    .expect("serialisable");
    std::fs::write(&out, text).unwrap_or_else(|e| panic!("writing {}: {e}", out.display()));
    eprintln!("wrote {} instances to {}", 4 * per_family, out.display());
    eprintln!(
        "limbs method on skeleton_h1: median {:.1} us graphs to X*, {:.1} us with d_C and the QAP objective reported",
        1e6 * median(limbs_times.iter().map(|t| t.0).collect()),
        1e6 * median(limbs_times.iter().map(|t| t.1).collect())
    );
}
