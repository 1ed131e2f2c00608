//! `kinecorr match`: X* and d_C between two descriptions at rest.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Result;
use kinecorr_correspondence::{Matcher, Method};
use serde::Serialize;

use crate::embodiment_file;

/// Arguments of `kinecorr match`.
#[derive(clap::Args, Debug)]
pub struct MatchArgs {
    /// The expert: a URDF, a BVH motion, or a DeepMimic motion (matched at its rest frame).
    #[arg(long)]
    expert: PathBuf,
    /// The learner: a URDF, a BVH motion, or a DeepMimic motion.
    #[arg(long)]
    learner: PathBuf,
    /// Skeleton URDF of a DeepMimic expert motion (default: humanoid.urdf beside it).
    #[arg(long)]
    expert_skeleton: Option<PathBuf>,
    /// Skeleton URDF of a DeepMimic learner motion (default: humanoid.urdf beside it).
    #[arg(long)]
    learner_skeleton: Option<PathBuf>,
    #[command(flatten)]
    bvh: crate::bvh_args::BvhArgs,
    /// Correspondence configuration (TOML); documented defaults when omitted.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
    /// Also draw X* into this file (.png or .svg, read from the name): both bodies at rest,
    /// front and side views, each matched pair in its own colour and number, unmatched nodes
    /// hollow.
    #[arg(long, value_name = "FILE.png|FILE.svg")]
    picture: Option<PathBuf>,
}

#[derive(Serialize)]
struct Pair<'a> {
    expert: &'a str,
    learner: &'a str,
    distance: f64,
}

#[derive(Serialize)]
struct Report<'a> {
    pairs: Vec<Pair<'a>>,
    unmatched_expert: Vec<String>,
    unmatched_learner: Vec<String>,
    method: Method,
    notes: &'a [String],
    confidence: Option<f64>,
    objective: f64,
    d_c: f64,
}

pub fn run(args: &MatchArgs) -> Result<()> {
    if let Some(p) = &args.picture {
        crate::picture::Format::of(p)?;
    }
    let config = embodiment_file::config(args.config.as_deref())?;
    let bvh = args.bvh.options()?;
    let expert = embodiment_file::load(
        &args.expert,
        args.expert_skeleton.as_deref(),
        &bvh,
        config.expert_graph(),
    )?;
    let learner = embodiment_file::load(
        &args.learner,
        args.learner_skeleton.as_deref(),
        &bvh,
        config.learner_graph(),
    )?;
    let mut matcher = Matcher::new(config);
    let result = matcher.solve(&expert.graph, &learner.graph)?;
    let (en, ln) = (&expert.graph.topology.names, &learner.graph.topology.names);
    let pairs: Vec<Pair> = result
        .correspondence
        .pairs
        .iter()
        .zip(&result.distances)
        .map(|(&(i, a), &distance)| Pair {
            expert: &en[i],
            learner: &ln[a],
            distance,
        })
        .collect();
    let matched_e: Vec<usize> = result.correspondence.pairs.iter().map(|p| p.0).collect();
    let matched_l: Vec<usize> = result.correspondence.pairs.iter().map(|p| p.1).collect();
    if let Some(path) = &args.picture {
        picture(path, args, [&expert, &learner], &result)?;
    }
    let mut out = String::new();
    if args.json {
        let report = Report {
            pairs,
            unmatched_expert: unmatched(en, &matched_e),
            unmatched_learner: unmatched(ln, &matched_l),
            method: result.method,
            notes: &result.notes,
            confidence: result.confidence,
            objective: result.objective,
            d_c: result.d_c,
        };
        writeln!(out, "{}", serde_json::to_string(&report)?)?;
        return crate::stdout::print(&out);
    }
    text(&mut out, args, [&expert, &learner], &result, &pairs)?;
    crate::stdout::print(&out)
}

/// X* drawn as `--picture` asks: both graphs at rest, front and side, each pair in its colour.
fn picture(
    path: &std::path::Path,
    args: &MatchArgs,
    [expert, learner]: [&embodiment_file::LoadedEmbodiment; 2],
    result: &kinecorr_correspondence::MatchResult,
) -> Result<()> {
    let title = |l: &embodiment_file::LoadedEmbodiment, role: &str, file: &std::path::Path| {
        format!(
            "{role}: {} ({} nodes) from {}",
            l.embodiment.model().name(),
            l.graph.len(),
            file.file_name()
                .map(|f| f.to_string_lossy())
                .unwrap_or_default()
        )
    };
    let caption = format!(
        "X* by the {} method: {} pairs, {} and {} nodes unmatched (hollow){}",
        serde_json::to_string(&result.method)?.trim_matches('"'),
        result.correspondence.pairs.len(),
        expert.graph.len() - result.correspondence.pairs.len(),
        learner.graph.len() - result.correspondence.pairs.len(),
        result
            .confidence
            .map(|c| format!(", confidence {c:.2}"))
            .unwrap_or_default()
    );
    crate::picture::write(
        path,
        [
            crate::picture::Side {
                title: title(expert, "expert", &args.expert),
                graph: &expert.graph,
            },
            crate::picture::Side {
                title: title(learner, "learner", &args.learner),
                graph: &learner.graph,
            },
        ],
        &result.correspondence.pairs,
        &caption,
    )?;
    Ok(())
}

/// The human-readable report: both graphs, the pairs with their d^v, what stayed unmatched, the
/// method and its notes, the confidence, the objective and d_C.
fn text(
    out: &mut String,
    args: &MatchArgs,
    [expert, learner]: [&embodiment_file::LoadedEmbodiment; 2],
    result: &kinecorr_correspondence::MatchResult,
    pairs: &[Pair],
) -> Result<()> {
    let (en, ln) = (&expert.graph.topology.names, &learner.graph.topology.names);
    let matched_e: Vec<usize> = result.correspondence.pairs.iter().map(|p| p.0).collect();
    let matched_l: Vec<usize> = result.correspondence.pairs.iter().map(|p| p.1).collect();
    let (em, lm) = (expert.embodiment.model(), learner.embodiment.model());
    writeln!(
        out,
        "expert:  {} ({} nodes, {} edges) from {}",
        em.name(),
        en.len(),
        expert.graph.topology.edges.len(),
        args.expert.display()
    )?;
    writeln!(
        out,
        "learner: {} ({} nodes, {} edges) from {}",
        lm.name(),
        ln.len(),
        learner.graph.topology.edges.len(),
        args.learner.display()
    )?;
    let width = en.iter().map(|n| n.len()).max().unwrap_or(6).max(6);
    let lwidth = ln.iter().map(|n| n.len()).max().unwrap_or(7).max(7);
    writeln!(
        out,
        "\n{:<width$}  {:<lwidth$}  {:>10}",
        "expert", "learner", "d^v (m)"
    )?;
    for p in pairs {
        writeln!(
            out,
            "{:<width$}  {:<lwidth$}  {:>10.4}",
            p.expert, p.learner, p.distance
        )?;
    }
    for (side, names, matched) in [("expert", en, &matched_e), ("learner", ln, &matched_l)] {
        let u = unmatched(names, matched);
        if !u.is_empty() {
            writeln!(out, "\nunmatched {side} nodes: {}", u.join(", "))?;
        }
    }
    let why = match result.method {
        Method::Limbs => "humanoids chain by chain; a node without a counterpart stays unmatched",
        Method::Tree => {
            "a tree mapping in each body's own frame; a node without a counterpart stays unmatched"
        }
        Method::Qap => {
            "the paper's QAP: min(n1, n2) nodes are matched, the rest of the larger graph is not"
        }
    };
    writeln!(
        out,
        "method: {} ({why})",
        serde_json::to_string(&result.method)?.trim_matches('"')
    )?;
    for note in &result.notes {
        writeln!(out, "  {note}")?;
    }
    if let Some(c) = result.confidence {
        writeln!(
            out,
            "confidence: {c:.2} (the smaller body's chain nodes: summed margins within the slack over their number)"
        )?;
    }
    writeln!(
        out,
        "\nobjective vec(X)^T K vec(X): {:.6}",
        result.objective
    )?;
    writeln!(out, "d_C = tr(X* D^T): {:.6} m", result.d_c)?;
    Ok(())
}

/// The names of the nodes not in `matched`.
fn unmatched(names: &[String], matched: &[usize]) -> Vec<String> {
    (0..names.len())
        .filter(|k| !matched.contains(k))
        .map(|k| names[k].clone())
        .collect()
}
