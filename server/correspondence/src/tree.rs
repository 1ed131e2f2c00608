//! A graph as a tree rooted at its node 0, with rest positions: the walks the matchers and the
//! body frame share (paths, subtrees, geodesics, a geometric order for tie-breaks).

use std::sync::Arc;

use nalgebra::{Isometry3, Rotation3, Vector3};

use crate::graph::{EmbodimentGraph, GraphTopology};

/// Each node's children, end to end in one buffer (`children[i]` is a slice): a tree of a few
/// dozen nodes is built for every match, and one allocation per node was most of its cost.
#[derive(Clone, Debug, Default)]
pub(crate) struct Children {
    flat: Vec<usize>,
    /// Where node `i`'s children lie in `flat`.
    span: Vec<(usize, usize)>,
}

impl Children {
    /// How many nodes.
    pub(crate) fn len(&self) -> usize {
        self.span.len()
    }

    /// Each node's children, in node order.
    pub(crate) fn iter(&self) -> impl Iterator<Item = &[usize]> {
        self.span.iter().map(|&(a, b)| &self.flat[a..b])
    }
}

impl std::ops::Index<usize> for Children {
    type Output = [usize];
    fn index(&self, i: usize) -> &[usize] {
        let (a, b) = self.span[i];
        &self.flat[a..b]
    }
}

impl std::ops::IndexMut<usize> for Children {
    fn index_mut(&mut self, i: usize) -> &mut [usize] {
        let (a, b) = self.span[i];
        &mut self.flat[a..b]
    }
}

/// The tree of a graph rooted at node 0, with rest positions.
pub(crate) struct Tree {
    pub(crate) parent: Vec<Option<usize>>,
    pub(crate) children: Children,
    pub(crate) pos: Vec<Vector3<f64>>,
    /// Each node's fold direction (`GraphTopology::folds`) in world axes.
    pub(crate) folds: Vec<Option<Vector3<f64>>>,
    /// Whether each node's joint is fixed (`GraphTopology::fixed`).
    pub(crate) fixed: Vec<bool>,
    /// The description's own forward: its root's x axis, horizontal (world x where the root's
    /// x points up or down). What the body frame falls back on where the graph cannot tell.
    pub(crate) heading: Vector3<f64>,
}

impl Tree {
    pub(crate) fn new(g: &EmbodimentGraph) -> Self {
        let n = g.len();
        // Neighbours end to end, in edge order.
        let mut at = vec![0usize; n + 1];
        for &[i, j] in &g.topology.edges {
            at[i + 1] += 1;
            at[j + 1] += 1;
        }
        for i in 0..n {
            at[i + 1] += at[i];
        }
        let mut fill = at.clone();
        let mut adj = vec![0usize; at[n]];
        for &[i, j] in &g.topology.edges {
            adj[fill[i]] = j;
            fill[i] += 1;
            adj[fill[j]] = i;
            fill[j] += 1;
        }
        // A walk from the root: a node's unseen neighbours are its children, found together.
        let mut parent = vec![None; n];
        let mut children = Children {
            flat: Vec::with_capacity(n),
            span: vec![(0, 0); n],
        };
        let mut seen = vec![false; n];
        let mut stack = vec![0];
        seen[0] = true;
        while let Some(i) = stack.pop() {
            let start = children.flat.len();
            for &j in &adj[at[i]..at[i + 1]] {
                if !seen[j] {
                    seen[j] = true;
                    parent[j] = Some(i);
                    children.flat.push(j);
                    stack.push(j);
                }
            }
            children.span[i] = (start, children.flat.len());
        }
        let pos = g.poses.iter().map(|p| p.translation.vector).collect();
        let folds = g
            .poses
            .iter()
            .zip(&g.topology.folds)
            .map(|(p, f)| f.map(|a| p.rotation * a))
            .collect();
        let x = g
            .poses
            .first()
            .map_or(Vector3::x(), |p| p.rotation * Vector3::x());
        let flat = Vector3::new(x.x, x.y, 0.0);
        let heading = if flat.norm() > 1e-6 {
            flat.normalize()
        } else {
            Vector3::x()
        };
        Self {
            parent,
            children,
            pos,
            folds,
            fixed: g.topology.fixed.clone(),
            heading,
        }
    }

    pub(crate) fn to_root(&self, mut i: usize) -> Vec<usize> {
        let mut out = vec![i];
        while let Some(p) = self.parent[i] {
            out.push(p);
            i = p;
        }
        out
    }

    pub(crate) fn lca(&self, a: usize, b: usize) -> usize {
        let up = self.to_root(a);
        *self
            .to_root(b)
            .iter()
            .find(|x| up.contains(x))
            .expect("one tree")
    }

    /// Nodes from `a` to `b` along the tree, both included.
    pub(crate) fn path(&self, a: usize, b: usize) -> Vec<usize> {
        let c = self.lca(a, b);
        let mut up = self.to_root(a);
        up.truncate(up.iter().position(|&x| x == c).unwrap() + 1);
        let mut down = self.to_root(b);
        down.truncate(down.iter().position(|&x| x == c).unwrap());
        down.reverse();
        up.extend(down);
        up
    }

    pub(crate) fn subtree(&self, i: usize) -> Vec<usize> {
        let mut out = Vec::new();
        let mut stack = vec![i];
        while let Some(x) = stack.pop() {
            out.push(x);
            stack.extend(&self.children[x]);
        }
        out
    }

    /// The subtree below `root` as a graph of its own (its nodes, `root` first, and the graph),
    /// placed at `root` and turned by `turn`: a hand or a gripper handed to `tree_match` alone.
    pub(crate) fn subgraph(
        &self,
        root: usize,
        turn: &Rotation3<f64>,
    ) -> (Vec<usize>, EmbodimentGraph) {
        let nodes = self.subtree(root);
        let local = |x: usize| nodes.iter().position(|&n| n == x).expect("in the subtree");
        let edges = nodes[1..]
            .iter()
            .map(|&x| [local(self.parent[x].expect("below the root")), local(x)])
            .collect();
        let names = nodes.iter().map(|x| x.to_string()).collect();
        let mut topology = GraphTopology::new(names, edges).expect("a subtree is a tree");
        topology.fixed = nodes.iter().map(|&x| self.fixed[x]).collect();
        let poses = nodes
            .iter()
            .map(|&x| {
                let v = turn * (self.pos[x] - self.pos[root]);
                Isometry3::translation(v.x, v.y, v.z)
            })
            .collect();
        (nodes, EmbodimentGraph::new(Arc::new(topology), poses))
    }

    /// Path length along the edges from `a` to every node.
    pub(crate) fn geodesic(&self, a: usize) -> Vec<f64> {
        let n = self.pos.len();
        let mut d = vec![f64::NAN; n];
        d[a] = 0.0;
        let mut stack = vec![a];
        while let Some(x) = stack.pop() {
            let next = self.children[x].iter().copied().chain(self.parent[x]);
            for y in next {
                if d[y].is_nan() {
                    d[y] = d[x] + (self.pos[y] - self.pos[x]).norm();
                    stack.push(y);
                }
            }
        }
        d
    }

    /// A total order by geometry alone (z, then y, then x, to the micrometre), for tie-breaks
    /// that do not depend on node order.
    pub(crate) fn geometric_key(&self, i: usize) -> [i64; 3] {
        let p = self.pos[i];
        let r = |v: f64| (v * 1e6).round() as i64;
        [r(p.z), r(p.y), r(p.x)]
    }
}
