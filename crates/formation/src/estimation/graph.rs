//! The followers' communication graph (docs/method.md §5, paper eq. 2, Assumption 2,
//! Lemma 1).
//!
//! Followers are numbered `0…n−1` here and `1…n` in scenario files and messages.
//! `a_ij = a_ji > 0` weighs the undirected link between followers `i` and `j`;
//! `a_i0 > 0` when follower `i` hears the leader. The matrix of the estimator is
//! `H = L + diag(a_10 … a_n0)`: `H_ii = deg_i + a_i0`, `H_ij = −a_ij`.

use crate::estimation::cholesky::{FactorError, Row, SparseCholesky};
use crate::model::robot::Robot;
use std::fmt;

/// Which list of a topology an item came from (for error messages).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum List {
    /// The followers that hear the leader.
    Leader,
    /// The follower–follower edges.
    Edges,
}

/// An unchecked description of a communication graph, as written in a scenario.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Topology {
    /// Number of followers `n`.
    pub followers: usize,
    /// `(i, a_i0)`: follower `i` hears the leader with weight `a_i0`.
    pub leader: Vec<(usize, f64)>,
    /// `(i, j, a_ij)`: an undirected link.
    pub edges: Vec<(usize, usize, f64)>,
}

/// One reason a [`Topology`] is not a valid communication graph. Positions are
/// 0-based indices into [`Topology::leader`] or [`Topology::edges`].
#[derive(Debug, Clone, PartialEq)]
pub enum GraphError {
    /// An index names no follower.
    UnknownFollower {
        list: List,
        position: usize,
        index: usize,
    },
    /// A weight is not a finite positive number.
    BadWeight {
        list: List,
        position: usize,
        weight: f64,
    },
    /// A follower is listed twice among those that hear the leader.
    DuplicateLeaderLink {
        position: usize,
        first: usize,
        follower: usize,
    },
    /// An edge from a follower to itself.
    SelfLoop { position: usize, follower: usize },
    /// The same undirected edge twice, in either direction.
    DuplicateEdge {
        position: usize,
        first: usize,
        i: usize,
        j: usize,
    },
    /// The follower graph is not connected (Assumption 2); the components, each
    /// sorted, ordered by their smallest follower.
    Disconnected { components: Vec<Vec<usize>> },
    /// No follower hears the leader (Assumption 2); also the case of a graph
    /// without followers.
    NoLeaderLink,
    /// `H` is not numerically positive definite although the graph meets
    /// Assumption 2: its weights overflow or span too many orders of magnitude.
    IllConditioned,
    /// The factor of `H` does not fit in memory (or in 32-bit indices).
    TooLarge,
}

impl GraphError {
    /// The list and position the error refers to, if it is about one item.
    pub fn item(&self) -> Option<(List, usize)> {
        match *self {
            GraphError::UnknownFollower { list, position, .. }
            | GraphError::BadWeight { list, position, .. } => Some((list, position)),
            GraphError::DuplicateLeaderLink { position, .. } => Some((List::Leader, position)),
            GraphError::SelfLoop { position, .. } | GraphError::DuplicateEdge { position, .. } => {
                Some((List::Edges, position))
            }
            GraphError::Disconnected { .. }
            | GraphError::NoLeaderLink
            | GraphError::IllConditioned
            | GraphError::TooLarge => None,
        }
    }
}

/// At most this many components, and members of each, are named in a message.
const NAMED: usize = 8;

/// Formats follower indices `0…` as the 1-based numbers users see: `{1, 2}`, or
/// `{1, 2, 3, … (40 in all)}` for a large set.
fn numbers(set: &[usize]) -> String {
    let mut inner: Vec<String> = set
        .iter()
        .take(NAMED)
        .map(|&i| Robot::Follower(i).team_number().to_string())
        .collect();
    if set.len() > NAMED {
        inner.push(format!("… ({} in all)", set.len()));
    }
    format!("{{{}}}", inner.join(", "))
}

impl fmt::Display for GraphError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GraphError::UnknownFollower { index, .. } => {
                write!(
                    f,
                    "follower {index} does not exist (followers are numbered from 1)"
                )
            }
            GraphError::BadWeight { weight, .. } => {
                write!(f, "weight {weight} is not a positive number")
            }
            GraphError::DuplicateLeaderLink {
                first, follower, ..
            } => write!(
                f,
                "{} is listed twice (first at position {})",
                Robot::Follower(*follower),
                first + 1
            ),
            GraphError::SelfLoop { follower, .. } => {
                write!(f, "edge from {} to itself", Robot::Follower(*follower))
            }
            GraphError::DuplicateEdge { first, i, j, .. } => write!(
                f,
                "duplicate edge {}–{} (already edge {})",
                Robot::Follower(*i).team_number(),
                Robot::Follower(*j).team_number(),
                first + 1
            ),
            GraphError::Disconnected { components } => {
                let mut parts: Vec<String> =
                    components.iter().take(NAMED).map(|c| numbers(c)).collect();
                if components.len() > NAMED {
                    parts.push(format!("… ({} components in all)", components.len()));
                }
                write!(
                    f,
                    "the follower graph is not connected (Assumption 2): followers {} are cut off from each other",
                    parts.join(" | ")
                )
            }
            GraphError::NoLeaderLink => {
                write!(
                    f,
                    "no follower hears the leader (Assumption 2 needs at least one)"
                )
            }
            GraphError::IllConditioned => write!(
                f,
                "H is not numerically positive definite: the weights overflow or span too many orders of magnitude"
            ),
            GraphError::TooLarge => write!(
                f,
                "the Cholesky factor of H does not fit in memory (or has more than 2^32 rows)"
            ),
        }
    }
}

impl Topology {
    /// The connected components of the follower graph (indices must be valid),
    /// each sorted, ordered by their smallest member.
    pub fn components(&self) -> Vec<Vec<usize>> {
        let n = self.followers;
        let mut parent: Vec<usize> = (0..n).collect();
        fn root(parent: &mut [usize], mut i: usize) -> usize {
            while parent[i] != i {
                parent[i] = parent[parent[i]];
                i = parent[i];
            }
            i
        }
        for &(i, j, _) in &self.edges {
            let (ri, rj) = (root(&mut parent, i), root(&mut parent, j));
            parent[ri.max(rj)] = ri.min(rj);
        }
        let mut by_root: Vec<Vec<usize>> = vec![Vec::new(); n];
        for i in 0..n {
            let r = root(&mut parent, i);
            by_root[r].push(i);
        }
        by_root.into_iter().filter(|c| !c.is_empty()).collect()
    }

    /// Every reason this topology violates the rules of docs/method.md §5, in list order; empty when valid.
    pub fn problems(&self) -> Vec<GraphError> {
        let n = self.followers;
        let mut errors = Vec::new();
        let weight_ok = |list, position, weight: f64, errors: &mut Vec<GraphError>| {
            if !(weight.is_finite() && weight > 0.0) {
                errors.push(GraphError::BadWeight {
                    list,
                    position,
                    weight,
                });
            }
        };
        let mut seen_leader = vec![None; n];
        for (position, &(i, w)) in self.leader.iter().enumerate() {
            weight_ok(List::Leader, position, w, &mut errors);
            if i >= n {
                errors.push(GraphError::UnknownFollower {
                    list: List::Leader,
                    position,
                    index: Robot::Follower(i).team_number(),
                });
            } else if let Some(first) = seen_leader[i] {
                errors.push(GraphError::DuplicateLeaderLink {
                    position,
                    first,
                    follower: i,
                });
            } else {
                seen_leader[i] = Some(position);
            }
        }
        let mut indices_ok = true;
        // Duplicates by sorting the normalised pairs: O(E log E), no hashing.
        let mut pairs: Vec<(usize, usize, usize)> = Vec::with_capacity(self.edges.len());
        for (position, &(i, j, w)) in self.edges.iter().enumerate() {
            weight_ok(List::Edges, position, w, &mut errors);
            for index in [i, j] {
                if index >= n {
                    indices_ok = false;
                    errors.push(GraphError::UnknownFollower {
                        list: List::Edges,
                        position,
                        index: Robot::Follower(index).team_number(),
                    });
                }
            }
            if i == j {
                errors.push(GraphError::SelfLoop {
                    position,
                    follower: i,
                });
            } else {
                pairs.push((i.min(j), i.max(j), position));
            }
        }
        pairs.sort_unstable();
        let mut duplicates = Vec::new();
        let mut group_first = 0;
        for k in 0..pairs.len() {
            let (i, j, position) = pairs[k];
            if k > 0 && (pairs[k - 1].0, pairs[k - 1].1) == (i, j) {
                let (a, b, _) = self.edges[position];
                duplicates.push(GraphError::DuplicateEdge {
                    position,
                    first: group_first,
                    i: a,
                    j: b,
                });
            } else {
                group_first = position;
            }
        }
        duplicates.sort_by_key(|e| e.item().map(|(_, p)| p));
        errors.extend(duplicates);
        if indices_ok && n > 0 {
            let components = self.components();
            if components.len() > 1 {
                errors.push(GraphError::Disconnected { components });
            }
        }
        if self.leader.is_empty() {
            errors.push(GraphError::NoLeaderLink);
        }
        errors
    }
}

/// Above this many followers, [`CommunicationGraph::eigenvalue_range`] (a dense
/// eigen-decomposition) is not computed.
pub const DENSE_ANALYSIS_UP_TO: usize = 2000;

/// A communication graph that satisfies Assumption 2 (connected, and at least one
/// follower hears the leader), so that `H` is symmetric positive definite
/// (Lemma 1). It cannot be built otherwise.
///
/// Links are stored compressed (`O(n + links)`), and `H` only through its sparse
/// Cholesky factor, computed once.
#[derive(Debug, Clone)]
pub struct CommunicationGraph {
    /// Follower `i`'s links are `adjacency[start[i]…start[i+1]]`, as `(j, a_ij)`.
    start: Vec<usize>,
    adjacency: Vec<(usize, f64)>,
    /// `a_i0`, zero for followers that do not hear the leader.
    leader_weight: Vec<f64>,
    factor: SparseCholesky,
}

impl CommunicationGraph {
    /// Checks `topology` against the rules of docs/method.md §5 and builds the graph, factoring `H` once.
    /// Returns every problem found otherwise.
    pub fn new(topology: &Topology) -> Result<Self, Vec<GraphError>> {
        let problems = topology.problems();
        if !problems.is_empty() {
            return Err(problems);
        }
        let n = topology.followers;
        let mut start = vec![0usize; n + 1];
        for &(i, j, _) in &topology.edges {
            start[i + 1] += 1;
            start[j + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut adjacency = vec![(0, 0.0); start[n]];
        for &(i, j, w) in &topology.edges {
            adjacency[fill[i]] = (j, w);
            fill[i] += 1;
            adjacency[fill[j]] = (i, w);
            fill[j] += 1;
        }
        drop(fill);
        let mut leader_weight = vec![0.0; n];
        for &(i, w) in &topology.leader {
            leader_weight[i] = w;
        }
        let mut graph = Self {
            start,
            adjacency,
            leader_weight,
            factor: SparseCholesky::new(0, []).expect("the empty matrix"),
        };
        // Lemma 1: Assumption 2 makes H positive definite, so this fails only
        // through a weight range that loses all precision.
        if graph.h_lower().any(|(_, _, h)| !h.is_finite()) {
            return Err(vec![GraphError::IllConditioned]);
        }
        graph.factor = SparseCholesky::new(n, graph.h_lower()).map_err(|e| {
            vec![match e {
                FactorError::NotPositiveDefinite => GraphError::IllConditioned,
                FactorError::TooLarge => GraphError::TooLarge,
            }]
        })?;
        Ok(graph)
    }

    /// Number of followers `n`.
    pub fn followers(&self) -> usize {
        self.leader_weight.len()
    }

    /// Number of undirected follower–follower links.
    pub fn links(&self) -> usize {
        self.adjacency.len() / 2
    }

    /// `(j, a_ij)` for each neighbour `j` of follower `i`.
    #[inline]
    pub fn neighbours(&self, i: usize) -> &[(usize, f64)] {
        &self.adjacency[self.start[i]..self.start[i + 1]]
    }

    /// Every undirected link once, as `(i, j, a_ij)` with `i < j`, in order.
    pub fn edges(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        (0..self.followers()).flat_map(move |i| {
            self.neighbours(i)
                .iter()
                .filter(move |&&(j, _)| j > i)
                .map(move |&(j, w)| (i, j, w))
        })
    }

    /// `a_i0`: the weight with which follower `i` hears the leader, 0 if it does not.
    #[inline]
    pub fn leader_weight(&self, i: usize) -> f64 {
        self.leader_weight[i]
    }

    /// `deg_i = Σ_j a_ij`.
    pub fn degree(&self, i: usize) -> f64 {
        self.neighbours(i).iter().map(|&(_, w)| w).sum()
    }

    /// The followers that hear the leader, in increasing order.
    pub fn hears_leader(&self) -> Vec<usize> {
        (0..self.followers())
            .filter(|&i| self.leader_weight[i] > 0.0)
            .collect()
    }

    /// The lower triangle of `H = L + diag(a_i0)` as `(row, column, value)`:
    /// `H_ii = deg_i + a_i0`, and `H_ij = −a_ij` for each link with `i > j`.
    pub fn h_lower(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        (0..self.followers()).flat_map(move |i| {
            let diagonal = (i, i, self.degree(i) + self.leader_weight[i]);
            std::iter::once(diagonal).chain(
                self.neighbours(i)
                    .iter()
                    .filter(move |&&(j, _)| j < i)
                    .map(move |&(j, w)| (i, j, -w)),
            )
        })
    }

    /// The Cholesky factor of `H`.
    pub fn factor(&self) -> &SparseCholesky {
        &self.factor
    }

    /// Solves `H·X = B` for three right-hand sides, row `i` for follower `i`. A
    /// convenience that allocates its workspace; the estimator keeps one instead
    /// (see [`SparseCholesky::solve`]).
    pub fn solve(&self, b: &[Row]) -> Vec<Row> {
        assert_eq!(b.len(), self.followers(), "one row per follower");
        self.factor.solve_rows(b, false)
    }

    /// `(λ_min, λ_max)` of `H`, by a dense eigen-decomposition: `None` above
    /// [`DENSE_ANALYSIS_UP_TO`] followers.
    pub fn eigenvalue_range(&self) -> Option<(f64, f64)> {
        let n = self.followers();
        if n > DENSE_ANALYSIS_UP_TO {
            return None;
        }
        let mut h = nalgebra::DMatrix::zeros(n, n);
        for (i, j, v) in self.h_lower() {
            h[(i, j)] = v;
            h[(j, i)] = v;
        }
        let eig = h.symmetric_eigenvalues();
        let min = eig.iter().copied().fold(f64::INFINITY, f64::min);
        let max = eig.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Some((min, max))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Cholesky, DMatrix};
    use proptest::prelude::*;

    /// `H` as a dense matrix, straight from the topology (repeated links add up).
    fn h_matrix(t: &Topology) -> DMatrix<f64> {
        let n = t.followers;
        let mut h = DMatrix::zeros(n, n);
        for &(i, w) in &t.leader {
            h[(i, i)] += w;
        }
        for &(i, j, w) in &t.edges {
            h[(i, i)] += w;
            h[(j, j)] += w;
            h[(i, j)] -= w;
            h[(j, i)] -= w;
        }
        h
    }

    fn path3() -> Topology {
        Topology {
            followers: 3,
            leader: vec![(0, 1.0)],
            edges: vec![(0, 1, 1.0), (1, 2, 1.0)],
        }
    }

    #[test]
    fn h_of_a_small_weighted_graph() {
        // Leader → 1 (weight 2), links 1–2 (0.5), 2–3 (3).
        let t = Topology {
            followers: 3,
            leader: vec![(0, 2.0)],
            edges: vec![(0, 1, 0.5), (1, 2, 3.0)],
        };
        let expected =
            DMatrix::from_row_slice(3, 3, &[2.5, -0.5, 0.0, -0.5, 3.5, -3.0, 0.0, -3.0, 3.0]);
        assert_eq!(h_matrix(&t), expected);
        let g = CommunicationGraph::new(&t).unwrap();
        assert_eq!(g.degree(1), 3.5);
        assert_eq!(g.leader_weight(0), 2.0);
        assert_eq!(g.leader_weight(2), 0.0);
        assert_eq!(g.hears_leader(), vec![0]);
    }

    #[test]
    fn eigenvalues_of_the_paper_path() {
        // H = [[2,−1,0],[−1,2,−1],[0,−1,1]]: eigenvalues 2 − 2cos(kπ/7)·… ; its
        // characteristic polynomial is λ³ − 5λ² + 6λ − 1.
        let (lo, hi) = CommunicationGraph::new(&path3())
            .unwrap()
            .eigenvalue_range()
            .unwrap();
        for l in [lo, hi] {
            assert!((l * l * l - 5.0 * l * l + 6.0 * l - 1.0).abs() < 1e-12);
        }
        assert!(lo > 0.19 && lo < 0.2 && hi > 3.24 && hi < 3.25);
    }

    #[test]
    fn rejections_name_each_problem() {
        let t = Topology {
            followers: 3,
            leader: vec![(0, 1.0), (0, 1.0), (5, -1.0)],
            edges: vec![(0, 1, 1.0), (1, 0, 1.0), (2, 2, 1.0)],
        };
        let p = t.problems();
        assert!(p.contains(&GraphError::DuplicateLeaderLink {
            position: 1,
            first: 0,
            follower: 0
        }));
        assert!(p.contains(&GraphError::UnknownFollower {
            list: List::Leader,
            position: 2,
            index: 6
        }));
        assert!(p.contains(&GraphError::BadWeight {
            list: List::Leader,
            position: 2,
            weight: -1.0
        }));
        assert!(p.contains(&GraphError::DuplicateEdge {
            position: 1,
            first: 0,
            i: 1,
            j: 0
        }));
        assert!(p.contains(&GraphError::SelfLoop {
            position: 2,
            follower: 2
        }));
        assert!(p.contains(&GraphError::Disconnected {
            components: vec![vec![0, 1], vec![2]]
        }));
        let none = Topology {
            leader: vec![],
            ..path3()
        };
        assert_eq!(none.problems(), vec![GraphError::NoLeaderLink]);
        assert!(CommunicationGraph::new(&none).is_err());
    }

    fn random_topology() -> impl Strategy<Value = Topology> {
        (1usize..8).prop_flat_map(|n| {
            let pairs: Vec<(usize, usize)> = (0..n)
                .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
                .collect();
            let m = pairs.len();
            (
                Just(n),
                proptest::collection::vec((any::<bool>(), 0.1f64..5.0), n),
                proptest::collection::vec((any::<bool>(), 0.1f64..5.0), m),
                Just(pairs),
            )
                .prop_map(|(n, lead, edge, pairs)| Topology {
                    followers: n,
                    leader: lead
                        .iter()
                        .enumerate()
                        .filter(|(_, (on, _))| *on)
                        .map(|(i, &(_, w))| (i, w))
                        .collect(),
                    edges: pairs
                        .iter()
                        .zip(&edge)
                        .filter(|(_, (on, _))| *on)
                        .map(|(&(i, j), &(_, w))| (i, j, w))
                        .collect(),
                })
        })
    }

    proptest! {
        /// Lemma 1 and its converse: H is positive definite exactly when every
        /// connected component hears the leader. Assumption 2 (connected, at least
        /// one leader link) is the special case of one component, so it implies PD;
        /// a disconnected graph whose every component hears the leader is PD too,
        /// but docs/method.md §5 still rejects it.
        #[test]
        fn h_is_positive_definite_exactly_when_every_component_hears_the_leader(t in random_topology()) {
            // Numerically, by its spectrum: a Cholesky factorisation can succeed on a
            // singular H through rounding.
            let eig = h_matrix(&t).symmetric_eigenvalues();
            let max = eig.iter().copied().fold(0.0, f64::max);
            let pd = eig.iter().all(|&l| l > 1e-9 * max);
            let lead: Vec<bool> = (0..t.followers).map(|i| t.leader.iter().any(|&(j, _)| j == i)).collect();
            let components = t.components();
            let every_component_hears = components.iter().all(|c| c.iter().any(|&i| lead[i]));
            prop_assert_eq!(pd, every_component_hears);
            let assumption2 = t.problems().is_empty();
            prop_assert_eq!(assumption2, components.len() == 1 && !t.leader.is_empty());
            if assumption2 {
                prop_assert!(pd);
                let (lo, _) = CommunicationGraph::new(&t).unwrap().eigenvalue_range().unwrap();
                prop_assert!(lo > 0.0);
            }
        }

        /// The sparse factor's solve agrees with nalgebra's dense Cholesky solve.
        #[test]
        fn solve_agrees_with_nalgebra(t in random_topology(), seed in proptest::collection::vec(-5.0f64..5.0, 8)) {
            if let Ok(g) = CommunicationGraph::new(&t) {
                let h = h_matrix(&t);
                let b = nalgebra::DVector::from_iterator(t.followers, seed.iter().copied().take(t.followers));
                let expected = Cholesky::new(h.clone()).unwrap().solve(&b);
                // Three right-hand sides at once: b, 2b and −b.
                let rows: Vec<Row> = b.iter().map(|&v| [v, 2.0 * v, -v]).collect();
                let x = g.solve(&rows);
                for (a, e) in x.iter().zip(expected.iter()) {
                    prop_assert!((a[0] - e).abs() <= 1e-9 * (1.0 + e.abs()), "{} vs {}", a[0], e);
                    prop_assert!((a[1] - 2.0 * e).abs() <= 2e-9 * (1.0 + e.abs()));
                    prop_assert!((a[2] + e).abs() <= 1e-9 * (1.0 + e.abs()));
                }
                // The lower triangle given to the factor is H's.
                for (i, j, v) in g.h_lower() {
                    prop_assert!((v - h[(i, j)]).abs() <= 1e-12 * h[(i, j)].abs());
                }
            }
        }

        /// Laplacian rows sum to zero, so H·1 = a (the leader weights).
        #[test]
        fn h_times_ones_is_the_leader_weights(t in random_topology()) {
            let h = h_matrix(&t);
            for i in 0..t.followers {
                let row: f64 = h.row(i).iter().sum();
                let a: f64 = t.leader.iter().filter(|&&(j, _)| j == i).map(|&(_, w)| w).sum();
                prop_assert!((row - a).abs() < 1e-12);
            }
        }
    }
}
