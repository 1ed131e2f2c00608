//! Graphs the matcher cannot place get an error naming what they hold, never a silent X*.

use std::sync::Arc;

use kinecorr_correspondence::{
    CorrespondenceConfig, EmbodimentGraph, Error, GraphTopology, Matcher, Method,
};
use nalgebra::Isometry3;

fn graph(names: &[&str], edges: Vec<[usize; 2]>) -> EmbodimentGraph {
    let names: Vec<String> = names.iter().map(|s| s.to_string()).collect();
    let poses = (0..names.len())
        .map(|k| Isometry3::translation(0.0, 0.1 * k as f64, 1.0 - 0.2 * k as f64))
        .collect();
    EmbodimentGraph::new(Arc::new(GraphTopology::new(names, edges).unwrap()), poses)
}

fn chain(n: usize) -> EmbodimentGraph {
    let names: Vec<String> = (0..n).map(|k| format!("j{k}")).collect();
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    graph(&names, (1..n).map(|k| [k - 1, k]).collect())
}

#[test]
fn a_single_node_is_refused_by_side() {
    for method in [Method::Limbs, Method::Qap] {
        let cfg = CorrespondenceConfig {
            method,
            ..Default::default()
        };
        let err = Matcher::new(cfg.clone())
            .solve(&graph(&["base"], vec![]), &chain(4))
            .unwrap_err();
        assert!(
            matches!(err, Error::Unmatchable { side: "expert", .. }),
            "{err}"
        );
        let text = err.to_string();
        assert!(text.contains("1 node (its root alone)"), "{text}");
        assert!(
            text.contains("expected one connected tree of at least two nodes"),
            "{text}"
        );
        let err = Matcher::new(cfg)
            .solve(&chain(4), &graph(&["base"], vec![]))
            .unwrap_err();
        assert!(
            err.to_string()
                .starts_with("learner graph cannot be matched"),
            "{err}"
        );
    }
}

#[test]
fn two_disconnected_parts_are_refused_naming_the_part_apart() {
    let g = graph(&["a", "b", "c", "d", "e"], vec![[0, 1], [1, 2], [3, 4]]);
    let err = Matcher::new(CorrespondenceConfig::default())
        .solve(&chain(5), &g)
        .unwrap_err()
        .to_string();
    assert!(err.contains("5 nodes in 2 disconnected parts"), "{err}");
    assert!(err.contains("2 node(s) from \"d\""), "{err}");
}

#[test]
fn a_two_node_pair_still_matches() {
    let r = Matcher::new(CorrespondenceConfig::default())
        .solve(&chain(2), &chain(2))
        .unwrap();
    assert!(!r.correspondence.pairs.is_empty());
    assert!(r.d_c.is_finite());
}
