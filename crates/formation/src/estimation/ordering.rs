//! The elimination order of the factor when the graph of `H` is a forest
//! (docs/method.md §13), where faer's approximate minimum degree leaves a chain.
//!
//! The graph of a symmetric matrix has an edge `i–j` for each nonzero `H_ij`,
//! `i ≠ j`. When it is a forest, eliminating every vertex after all its children
//! (each tree rooted anywhere) makes no fill: when a vertex is eliminated its
//! only neighbour left is its parent. The elimination tree is then the forest
//! itself. Each tree is rooted at a *centroid*, a vertex whose removal leaves no
//! part larger than half the tree, so the subtrees below the root hold at most
//! half the tree each and the parallel solve's tasks come in balanced halves — on
//! a path, the two halves on either side of its middle. Vertices are numbered in
//! a depth-first postorder, which keeps every subtree a contiguous range, as the
//! solve's schedule needs.

/// The elimination order of a forest on vertices `0…n−1` with the undirected
/// `edges` (`order[k]` is the vertex eliminated `k`-th), or `None` when the
/// edges do not form a forest (a cycle, or an edge listed twice).
pub fn forest(n: usize, edges: &[(u32, u32)]) -> Option<Vec<u32>> {
    // A forest of c trees has n − c edges.
    if edges.len() >= n.max(1) {
        return None;
    }
    let mut start = vec![0u32; n + 1];
    for &(a, b) in edges {
        start[a as usize + 1] += 1;
        start[b as usize + 1] += 1;
    }
    for v in 0..n {
        start[v + 1] += start[v];
    }
    let mut fill = start.clone();
    let mut adjacent = vec![0u32; 2 * edges.len()];
    for &(a, b) in edges {
        for (from, to) in [(a, b), (b, a)] {
            adjacent[fill[from as usize] as usize] = to;
            fill[from as usize] += 1;
        }
    }
    drop(fill);
    let neighbours = |v: usize| &adjacent[start[v] as usize..start[v + 1] as usize];

    // seen: reached by the breadth-first search of its tree; placed: numbered.
    let (mut seen, mut placed) = (vec![false; n], vec![false; n]);
    let mut parent = vec![0u32; n];
    // size[v]: vertices in v's subtree, rooted at the search's start;
    // heaviest[v]: the largest of its children's subtrees.
    let (mut size, mut heaviest) = (vec![1u32; n], vec![0u32; n]);
    let mut tree = Vec::new();
    let mut stack: Vec<(u32, u32)> = Vec::new();
    let mut order = Vec::with_capacity(n);
    let mut trees = 0;
    for root in 0..n {
        if seen[root] {
            continue;
        }
        trees += 1;
        tree.clear();
        tree.push(root as u32);
        seen[root] = true;
        let mut next = 0;
        while let Some(&v) = tree.get(next) {
            next += 1;
            for &w in neighbours(v as usize) {
                if !seen[w as usize] {
                    seen[w as usize] = true;
                    parent[w as usize] = v;
                    tree.push(w);
                }
            }
        }
        for &v in tree[1..].iter().rev() {
            let p = parent[v as usize] as usize;
            size[p] += size[v as usize];
            heaviest[p] = heaviest[p].max(size[v as usize]);
        }
        let total = tree.len() as u32;
        let centre = *tree
            .iter()
            .find(|&&v| heaviest[v as usize].max(total - size[v as usize]) <= total / 2)
            .expect("every tree has a centroid");
        placed[centre as usize] = true;
        stack.push((centre, start[centre as usize]));
        while let Some((v, cursor)) = stack.last_mut() {
            let v = *v as usize;
            if *cursor == start[v + 1] {
                order.push(v as u32);
                stack.pop();
                continue;
            }
            let w = adjacent[*cursor as usize];
            *cursor += 1;
            if !placed[w as usize] {
                placed[w as usize] = true;
                stack.push((w, start[w as usize]));
            }
        }
    }
    (edges.len() + trees == n).then_some(order)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `order` is a permutation in which every vertex comes after its
    /// neighbours but one (its parent): no fill.
    fn eliminates_without_fill(n: usize, edges: &[(u32, u32)], order: &[u32]) -> bool {
        let mut position = vec![usize::MAX; n];
        for (k, &v) in order.iter().enumerate() {
            if position[v as usize] != usize::MAX {
                return false;
            }
            position[v as usize] = k;
        }
        let mut later = vec![0; n];
        for &(a, b) in edges {
            let first = if position[a as usize] < position[b as usize] {
                a
            } else {
                b
            };
            later[first as usize] += 1;
        }
        order.len() == n && later.iter().all(|&l| l <= 1)
    }

    #[test]
    fn a_path_is_cut_at_its_middle_into_two_chains() {
        let n = 101;
        let edges: Vec<(u32, u32)> = (1..n as u32).map(|i| (i - 1, i)).collect();
        let order = forest(n, &edges).unwrap();
        assert!(eliminates_without_fill(n, &edges, &order));
        assert_eq!(order[n - 1], 50, "the middle is the root");
        // Two chains, each eliminated from its end towards the middle.
        let halves: Vec<u32> = (0..50).chain((51..101).rev()).collect();
        let (mut left, mut right) = (order[..100].to_vec(), halves.clone());
        left.sort_unstable();
        right.sort_unstable();
        assert_eq!(left, right);
        assert!(order[..50] == halves[..50] || order[..50] == halves[50..]);
    }

    #[test]
    fn a_star_and_isolated_vertices() {
        // A star around 3 and two vertices without edges.
        let edges = [(3, 0), (3, 1), (2, 3), (3, 4)];
        let order = forest(7, &edges).unwrap();
        assert!(eliminates_without_fill(7, &edges, &order));
        assert_eq!(order[4], 3, "the centre of the star comes after its leaves");
    }

    #[test]
    fn cycles_and_repeated_edges_are_not_forests() {
        assert_eq!(forest(3, &[(0, 1), (1, 2), (2, 0)]), None);
        assert_eq!(forest(4, &[(0, 1), (1, 2), (2, 0)]), None);
        assert_eq!(forest(3, &[(0, 1), (1, 0)]), None);
        assert_eq!(forest(0, &[]), Some(vec![]));
    }

    proptest::proptest! {
        /// Random trees (each vertex linked to an earlier one) and forests.
        #[test]
        fn random_forests_are_ordered_without_fill(
            links in proptest::collection::vec((0.0f64..1.0, proptest::bool::weighted(0.9)), 1..200),
        ) {
            let n = links.len();
            let edges: Vec<(u32, u32)> = links
                .iter()
                .enumerate()
                .skip(1)
                .filter(|(_, (_, linked))| *linked)
                .map(|(v, &(to, _))| (v as u32, (to * v as f64) as u32))
                .collect();
            let order = forest(n, &edges).unwrap();
            proptest::prop_assert!(eliminates_without_fill(n, &edges, &order));
        }
    }
}
