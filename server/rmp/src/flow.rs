//! RMPflow (Cheng et al., 2018): Riemannian motion policies on task spaces, combined over a tree
//! of task maps rooted at the configuration space.
//!
//! Each node maps its parent's space (the configuration space q for top-level nodes) into its
//! own, x = phi(y), with Jacobian J. A node may carry a leaf policy giving an RMP (f, M) in
//! natural form on its space. One cycle:
//! - **pushforward**: root to leaves, x = phi(y), xd = J yd, and the curvature term Jd yd;
//! - **pullback**: leaves to root, f_y += J^T (f_x - M_x Jd yd), M_y += J^T M_x J;
//! - **resolve**: qdd = M_root^+ f_root.

use nalgebra::{DMatrix, DVector};

/// A task map x = phi(y) from a parent space of `input_dim()` into `dim()` coordinates.
pub trait TaskMap<C>: Send {
    /// Dimension of the task space.
    fn dim(&self) -> usize;
    /// x = phi(y).
    fn eval(&mut self, ctx: &C, y: &[f64], x: &mut [f64]);
    /// x = phi(y) and J = d phi / d y (dim x input, already sized).
    fn jacobian(&mut self, ctx: &C, y: &[f64], x: &mut [f64], j: &mut DMatrix<f64>);
    /// Jd yd, the curvature term. The default is the second difference of phi along yd, which
    /// equals yd^T (d^2 phi / d y^2) yd to O(h^2) and needs no second derivatives.
    fn curvature(&mut self, ctx: &C, y: &[f64], yd: &[f64], out: &mut [f64]) {
        let speed = yd.iter().map(|v| v * v).sum::<f64>().sqrt();
        out.iter_mut().for_each(|o| *o = 0.0);
        if speed < 1e-12 {
            return;
        }
        let h = 1e-4 / speed;
        let mut plus = vec![0.0; out.len()];
        let mut minus = vec![0.0; out.len()];
        let mut mid = vec![0.0; out.len()];
        let shifted = |s: f64| {
            y.iter()
                .zip(yd)
                .map(|(a, b)| a + s * h * b)
                .collect::<Vec<_>>()
        };
        self.eval(ctx, &shifted(1.0), &mut plus);
        self.eval(ctx, &shifted(-1.0), &mut minus);
        self.eval(ctx, y, &mut mid);
        for k in 0..out.len() {
            out[k] = (plus[k] - 2.0 * mid[k] + minus[k]) / (h * h);
        }
    }
}

/// A leaf policy: an RMP (f, M) on its node's task space at (x, xd).
pub trait Policy<C>: Send {
    /// Writes f (sized dim) and M (dim x dim); both arrive zeroed.
    fn eval(&mut self, ctx: &C, x: &[f64], xd: &[f64], f: &mut DVector<f64>, m: &mut DMatrix<f64>);
}

/// A node of the tree.
pub struct Node<C> {
    /// Human-readable name (diagnostics: which RMP did what).
    pub name: String,
    parent: Option<usize>,
    map: Box<dyn TaskMap<C>>,
    policy: Option<Box<dyn Policy<C>>>,
    x: Vec<f64>,
    xd: Vec<f64>,
    j: DMatrix<f64>,
    curv: Vec<f64>,
    f: DVector<f64>,
    m: DMatrix<f64>,
    /// Scratch: f - M c and M J.
    fc: DVector<f64>,
    mj: DMatrix<f64>,
}

impl<C> Node<C> {
    /// The task-space position after the last pushforward.
    pub fn x(&self) -> &[f64] {
        &self.x
    }
    /// The task-space velocity after the last pushforward.
    pub fn xd(&self) -> &[f64] {
        &self.xd
    }
    /// The node's RMP after the last pullback (its own policy plus its children's, pulled back).
    pub fn rmp(&self) -> (&DVector<f64>, &DMatrix<f64>) {
        (&self.f, &self.m)
    }
}

/// Handle of a node, returned by [`RmpFlow::add`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NodeId(pub usize);

/// An RMP tree over an n-dimensional configuration space. Nodes are stored parents first.
pub struct RmpFlow<C> {
    n: usize,
    nodes: Vec<Node<C>>,
    /// Regularisation added to M_root's diagonal before solving (keeps the solve defined where no
    /// RMP has weight).
    pub regularization: f64,
    f_root: DVector<f64>,
    m_root: DMatrix<f64>,
}

impl<C> RmpFlow<C> {
    /// An empty tree over an `n`-dimensional configuration space.
    pub fn new(n: usize) -> Self {
        Self {
            n,
            nodes: Vec::new(),
            regularization: 1e-9,
            f_root: DVector::zeros(n),
            m_root: DMatrix::zeros(n, n),
        }
    }

    /// Adds a node under `parent` (`None`: the configuration space) with an optional leaf policy.
    pub fn add(
        &mut self,
        name: impl Into<String>,
        parent: Option<NodeId>,
        map: Box<dyn TaskMap<C>>,
        policy: Option<Box<dyn Policy<C>>>,
    ) -> NodeId {
        let input = match parent {
            None => self.n,
            Some(p) => self.nodes[p.0].map.dim(),
        };
        let d = map.dim();
        self.nodes.push(Node {
            name: name.into(),
            parent: parent.map(|p| p.0),
            map,
            policy,
            x: vec![0.0; d],
            xd: vec![0.0; d],
            j: DMatrix::zeros(d, input),
            curv: vec![0.0; d],
            f: DVector::zeros(d),
            m: DMatrix::zeros(d, d),
            fc: DVector::zeros(d),
            mj: DMatrix::zeros(d, input),
        });
        NodeId(self.nodes.len() - 1)
    }

    /// The nodes, parents first.
    pub fn nodes(&self) -> &[Node<C>] {
        &self.nodes
    }
    /// One node.
    pub fn node(&self, id: NodeId) -> &Node<C> {
        &self.nodes[id.0]
    }
    /// Configuration-space dimension.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Root to leaves: every node's x, xd, J and curvature term at (q, qd).
    pub fn pushforward(&mut self, ctx: &C, q: &[f64], qd: &[f64]) {
        for k in 0..self.nodes.len() {
            let (before, rest) = self.nodes.split_at_mut(k);
            let node = &mut rest[0];
            let (y, yd): (&[f64], &[f64]) = match node.parent {
                None => (q, qd),
                Some(p) => (&before[p].x, &before[p].xd),
            };
            node.map.jacobian(ctx, y, &mut node.x, &mut node.j);
            for (r, out) in node.xd.iter_mut().enumerate() {
                *out = (0..yd.len()).map(|c| node.j[(r, c)] * yd[c]).sum();
            }
            node.map.curvature(ctx, y, yd, &mut node.curv);
        }
    }

    /// Leaves to root: evaluates the policies at the pushed-forward states and pulls every RMP
    /// back to the configuration space.
    pub fn pullback(&mut self, ctx: &C) {
        for node in &mut self.nodes {
            node.f.fill(0.0);
            node.m.fill(0.0);
            if let Some(p) = node.policy.as_mut() {
                p.eval(ctx, &node.x, &node.xd, &mut node.f, &mut node.m);
            }
        }
        self.f_root.fill(0.0);
        self.m_root.fill(0.0);
        for k in (0..self.nodes.len()).rev() {
            let (before, rest) = self.nodes.split_at_mut(k);
            let node = &mut rest[0];
            if node.m.iter().all(|v| *v == 0.0) && node.f.iter().all(|v| *v == 0.0) {
                continue; // an inactive leaf (a barrier beyond its range) adds nothing
            }
            // f_y += J^T (f - M c), M_y += J^T M J, through the node's scratch buffers.
            let (f_parent, m_parent) = match node.parent {
                None => (&mut self.f_root, &mut self.m_root),
                Some(p) => (&mut before[p].f, &mut before[p].m),
            };
            let d = node.x.len();
            for r in 0..d {
                let mc: f64 = (0..d).map(|c| node.m[(r, c)] * node.curv[c]).sum();
                node.fc[r] = node.f[r] - mc;
            }
            node.mj.gemm(1.0, &node.m, &node.j, 0.0);
            f_parent.gemv_tr(1.0, &node.j, &node.fc, 1.0);
            m_parent.gemm_tr(1.0, &node.j, &node.mj, 1.0);
        }
    }

    /// The root RMP after [`Self::pullback`].
    pub fn root(&self) -> (&DVector<f64>, &DMatrix<f64>) {
        (&self.f_root, &self.m_root)
    }

    /// qdd = M_root^+ f_root (M_root is symmetric positive semi-definite: a regularised
    /// Cholesky solve, the pseudo-inverse by SVD where that fails).
    pub fn resolve(&self) -> DVector<f64> {
        let mut m = self.m_root.clone();
        for i in 0..self.n {
            m[(i, i)] += self.regularization;
        }
        match m.clone().cholesky() {
            Some(c) => c.solve(&self.f_root),
            None => m
                .svd(true, true)
                .solve(&self.f_root, 1e-12)
                .unwrap_or_else(|_| DVector::zeros(self.n)),
        }
    }

    /// pushforward, pullback and resolve: the acceleration at (q, qd).
    pub fn acceleration(&mut self, ctx: &C, q: &[f64], qd: &[f64]) -> DVector<f64> {
        self.pushforward(ctx, q, qd);
        self.pullback(ctx);
        self.resolve()
    }
}
