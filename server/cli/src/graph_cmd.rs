//! `kinecorr graph`: the embodiment graph of one description, for checking the folding rule.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Result;
use serde::Serialize;

use crate::embodiment_file;

/// Arguments of `kinecorr graph`.
#[derive(clap::Args, Debug)]
pub struct GraphArgs {
    /// The description: a URDF, a BVH motion, or a DeepMimic motion (at its rest frame).
    urdf: PathBuf,
    /// Skeleton URDF of a DeepMimic motion (default: humanoid.urdf beside it).
    #[arg(long)]
    skeleton: Option<PathBuf>,
    #[command(flatten)]
    bvh: crate::bvh_args::BvhArgs,
    /// Correspondence configuration (TOML), for its `[graph]` rule.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct Node<'a> {
    name: &'a str,
    degree: u32,
    position: [f64; 3],
}

#[derive(Serialize)]
struct Edge<'a> {
    from: &'a str,
    to: &'a str,
    length: f64,
}

#[derive(Serialize)]
struct Report<'a> {
    name: &'a str,
    nodes: Vec<Node<'a>>,
    edges: Vec<Edge<'a>>,
}

pub fn run(args: &GraphArgs) -> Result<()> {
    let config = embodiment_file::config(args.config.as_deref())?;
    let loaded = embodiment_file::load(
        &args.urdf,
        args.skeleton.as_deref(),
        &args.bvh.options()?,
        &config.graph,
    )?;
    let g = &loaded.graph;
    let t = &g.topology;
    let nodes: Vec<Node> = (0..g.len())
        .map(|i| {
            let p = g.poses[i].translation.vector;
            Node {
                name: &t.names[i],
                degree: t.degrees[i],
                position: [p.x, p.y, p.z],
            }
        })
        .collect();
    let edges: Vec<Edge> = t
        .edges
        .iter()
        .zip(g.edge_lengths())
        .map(|(&[i, j], length)| Edge {
            from: &t.names[i],
            to: &t.names[j],
            length,
        })
        .collect();
    let mut out = String::new();
    if args.json {
        writeln!(
            out,
            "{}",
            serde_json::to_string(&Report {
                name: loaded.embodiment.model().name(),
                nodes,
                edges
            })?
        )?;
        return crate::stdout::print(&out);
    }
    writeln!(
        out,
        "{}: {} nodes, {} edges (rest configuration)",
        loaded.embodiment.model().name(),
        nodes.len(),
        edges.len()
    )?;
    for n in &nodes {
        writeln!(
            out,
            "  {:<28} degree {}  at ({:+.4}, {:+.4}, {:+.4})",
            n.name, n.degree, n.position[0], n.position[1], n.position[2]
        )?;
    }
    for e in &edges {
        writeln!(out, "  {:<28} -> {:<28} {:.4} m", e.from, e.to, e.length)?;
    }
    crate::stdout::print(&out)
}
