//! The followers' communication graph (SPEC §5, paper eq. 2, Assumption 2,
//! Lemma 1).
//!
//! Followers are numbered `0…n−1` here and `1…n` in scenario files and messages.
//! `a_ij = a_ji > 0` weighs the undirected link between followers `i` and `j`;
//! `a_i0 > 0` when follower `i` hears the leader. The matrix of the estimator is
//! `H = L + diag(a_10 … a_n0)`: `H_ii = deg_i + a_i0`, `H_ij = −a_ij`.

use nalgebra::{Cholesky, DMatrix};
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
            | GraphError::IllConditioned => None,
        }
    }
}

/// Formats follower indices `0…` as the 1-based numbers users see: `{1, 2}`.
fn numbers(set: &[usize]) -> String {
    let inner: Vec<String> = set.iter().map(|i| (i + 1).to_string()).collect();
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
                "follower {} is listed twice (first at position {})",
                follower + 1,
                first + 1
            ),
            GraphError::SelfLoop { follower, .. } => {
                write!(f, "edge from follower {} to itself", follower + 1)
            }
            GraphError::DuplicateEdge { first, i, j, .. } => write!(
                f,
                "duplicate edge {}–{} (already edge {})",
                i + 1,
                j + 1,
                first + 1
            ),
            GraphError::Disconnected { components } => {
                let parts: Vec<String> = components.iter().map(|c| numbers(c)).collect();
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

    /// `H = L + diag(a_i0)` as a dense matrix (indices must be valid; repeated
    /// links add up).
    pub fn h_matrix(&self) -> DMatrix<f64> {
        let n = self.followers;
        let mut h = DMatrix::zeros(n, n);
        for &(i, w) in &self.leader {
            h[(i, i)] += w;
        }
        for &(i, j, w) in &self.edges {
            h[(i, i)] += w;
            h[(j, j)] += w;
            h[(i, j)] -= w;
            h[(j, i)] -= w;
        }
        h
    }

    /// Every reason this topology violates SPEC §5, in list order; empty when valid.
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
                    index: i + 1,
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
        let mut seen_edge = std::collections::HashMap::new();
        let mut indices_ok = true;
        for (position, &(i, j, w)) in self.edges.iter().enumerate() {
            weight_ok(List::Edges, position, w, &mut errors);
            for index in [i, j] {
                if index >= n {
                    indices_ok = false;
                    errors.push(GraphError::UnknownFollower {
                        list: List::Edges,
                        position,
                        index: index + 1,
                    });
                }
            }
            if i == j {
                errors.push(GraphError::SelfLoop {
                    position,
                    follower: i,
                });
            } else if let Some(&first) = seen_edge.get(&(i.min(j), i.max(j))) {
                errors.push(GraphError::DuplicateEdge {
                    position,
                    first,
                    i,
                    j,
                });
            } else {
                seen_edge.insert((i.min(j), i.max(j)), position);
            }
        }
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

/// A communication graph that satisfies Assumption 2 (connected, and at least one
/// follower hears the leader), so that `H` is symmetric positive definite
/// (Lemma 1). It cannot be built otherwise.
#[derive(Debug, Clone)]
pub struct CommunicationGraph {
    /// `neighbours[i]`: `(j, a_ij)` for every link of follower `i`.
    neighbours: Vec<Vec<(usize, f64)>>,
    /// `a_i0`, zero for followers that do not hear the leader.
    leader_weight: Vec<f64>,
    links: usize,
    h: DMatrix<f64>,
    /// The Cholesky factor `L` of `H = L·Lᵀ`, packed row by row: `L_ij` at
    /// `i(i+1)/2 + j` for `j ≤ i`.
    factor: Vec<f64>,
    /// `1/L_ii`.
    inverse_diagonal: Vec<f64>,
}

impl CommunicationGraph {
    /// Checks `topology` against SPEC §5 and builds the graph, factoring `H` once.
    /// Returns every problem found otherwise.
    pub fn new(topology: &Topology) -> Result<Self, Vec<GraphError>> {
        let problems = topology.problems();
        if !problems.is_empty() {
            return Err(problems);
        }
        let n = topology.followers;
        let mut neighbours = vec![Vec::new(); n];
        for &(i, j, w) in &topology.edges {
            neighbours[i].push((j, w));
            neighbours[j].push((i, w));
        }
        let mut leader_weight = vec![0.0; n];
        for &(i, w) in &topology.leader {
            leader_weight[i] = w;
        }
        let h = topology.h_matrix();
        // Lemma 1: Assumption 2 makes H positive definite, so this fails only
        // through a weight range that loses all precision.
        let ill = || vec![GraphError::IllConditioned];
        if h.iter().any(|x| !x.is_finite()) {
            return Err(ill());
        }
        let l = Cholesky::new(h.clone()).ok_or_else(ill)?.l();
        if (0..n).any(|i| !(l[(i, i)] > 0.0 && l[(i, i)].is_finite())) {
            return Err(ill());
        }
        let factor = (0..n)
            .flat_map(|i| (0..=i).map(move |j| (i, j)))
            .map(|(i, j)| l[(i, j)])
            .collect();
        let inverse_diagonal = (0..n).map(|i| 1.0 / l[(i, i)]).collect();
        Ok(Self {
            neighbours,
            leader_weight,
            links: topology.edges.len(),
            h,
            factor,
            inverse_diagonal,
        })
    }

    /// Number of followers `n`.
    pub fn followers(&self) -> usize {
        self.leader_weight.len()
    }

    /// Number of undirected follower–follower links.
    pub fn links(&self) -> usize {
        self.links
    }

    /// `(j, a_ij)` for each neighbour `j` of follower `i`.
    pub fn neighbours(&self, i: usize) -> &[(usize, f64)] {
        &self.neighbours[i]
    }

    /// Every undirected link once, as `(i, j, a_ij)` with `i < j`, in order.
    pub fn edges(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        self.neighbours.iter().enumerate().flat_map(|(i, links)| {
            links
                .iter()
                .filter(move |&&(j, _)| j > i)
                .map(move |&(j, w)| (i, j, w))
        })
    }

    /// `a_i0`: the weight with which follower `i` hears the leader, 0 if it does not.
    pub fn leader_weight(&self, i: usize) -> f64 {
        self.leader_weight[i]
    }

    /// `deg_i = Σ_j a_ij`.
    pub fn degree(&self, i: usize) -> f64 {
        self.neighbours[i].iter().map(|&(_, w)| w).sum()
    }

    /// The followers that hear the leader, in increasing order.
    pub fn hears_leader(&self) -> Vec<usize> {
        (0..self.followers())
            .filter(|&i| self.leader_weight[i] > 0.0)
            .collect()
    }

    /// `H = L + diag(a_i0)`.
    pub fn h(&self) -> &DMatrix<f64> {
        &self.h
    }

    /// Solves `H·X = B` in place for right-hand sides stored row by row (`b[i]`
    /// holds follower `i`'s `K` components), by forward and back substitution with
    /// the Cholesky factor computed once with the graph. The `K` systems are
    /// solved together, which keeps the processor busy. Allocation-free.
    ///
    /// # Panics
    /// If `b` does not have one row per follower.
    pub fn solve_in_place<const K: usize>(&self, b: &mut [[f64; K]]) {
        let n = self.followers();
        assert_eq!(b.len(), n, "one right-hand side row per follower");
        let row = |i: usize| &self.factor[i * (i + 1) / 2..(i + 1) * (i + 2) / 2];
        // L·Z = B
        for i in 0..n {
            let l = row(i);
            let mut s = b[i];
            for (lij, bj) in l[..i].iter().zip(&b[..i]) {
                for k in 0..K {
                    s[k] -= lij * bj[k];
                }
            }
            b[i] = s.map(|x| x * self.inverse_diagonal[i]);
        }
        // Lᵀ·X = Z
        for i in (0..n).rev() {
            let mut s = b[i];
            for (j, bj) in b.iter().enumerate().skip(i + 1) {
                let lji = row(j)[i];
                for k in 0..K {
                    s[k] -= lji * bj[k];
                }
            }
            b[i] = s.map(|x| x * self.inverse_diagonal[i]);
        }
    }

    /// `(λ_min, λ_max)` of `H`.
    pub fn eigenvalue_range(&self) -> (f64, f64) {
        let eig = self.h.clone().symmetric_eigenvalues();
        let min = eig.iter().copied().fold(f64::INFINITY, f64::min);
        let max = eig.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (min, max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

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
        assert_eq!(t.h_matrix(), expected);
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
            .eigenvalue_range();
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
        /// but SPEC §5 still rejects it.
        #[test]
        fn h_is_positive_definite_exactly_when_every_component_hears_the_leader(t in random_topology()) {
            // Numerically, by its spectrum: a Cholesky factorisation can succeed on a
            // singular H through rounding.
            let eig = t.h_matrix().symmetric_eigenvalues();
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
                let (lo, _) = CommunicationGraph::new(&t).unwrap().eigenvalue_range();
                prop_assert!(lo > 0.0);
            }
        }

        /// The packed substitution agrees with nalgebra's Cholesky solve.
        #[test]
        fn solve_in_place_agrees_with_nalgebra(t in random_topology(), seed in proptest::collection::vec(-5.0f64..5.0, 8)) {
            if let Ok(g) = CommunicationGraph::new(&t) {
                let b = nalgebra::DVector::from_iterator(t.followers, seed.iter().copied().take(t.followers));
                let expected = Cholesky::new(g.h().clone()).unwrap().solve(&b);
                // Two right-hand sides at once: b and 2b.
                let mut x: Vec<[f64; 2]> = b.iter().map(|&v| [v, 2.0 * v]).collect();
                g.solve_in_place(&mut x);
                for (a, e) in x.iter().zip(expected.iter()) {
                    prop_assert!((a[0] - e).abs() <= 1e-9 * (1.0 + e.abs()), "{} vs {}", a[0], e);
                    prop_assert!((a[1] - 2.0 * e).abs() <= 2e-9 * (1.0 + e.abs()));
                }
                // And it solves the system.
                let first: Vec<f64> = x.iter().map(|a| a[0]).collect();
                let back = g.h() * nalgebra::DVector::from_column_slice(&first);
                for (a, e) in back.iter().zip(b.iter()) {
                    prop_assert!((a - e).abs() <= 1e-9 * (1.0 + e.abs()));
                }
            }
        }

        /// Laplacian rows sum to zero, so H·1 = a (the leader weights).
        #[test]
        fn h_times_ones_is_the_leader_weights(t in random_topology()) {
            let h = t.h_matrix();
            for i in 0..t.followers {
                let row: f64 = h.row(i).iter().sum();
                let a: f64 = t.leader.iter().filter(|&&(j, _)| j == i).map(|&(_, w)| w).sum();
                prop_assert!((row - a).abs() < 1e-12);
            }
        }
    }
}
