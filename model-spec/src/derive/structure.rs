//! The sparsity structure of the dynamic stiffness `A = K − ω²M + iωC`: a minimum-degree
//! elimination order and the symbolic factorisation (fill) of `A = L D Lᵀ` in that order.
//!
//! Both consumers of the structure read it from here, so they factor in the same order with
//! the same fill: the code generator (`ridegen-codegen`, which emits a straight-line
//! factorisation) and the run-time planned path (`ridegen::planned`, which executes the same
//! schedule from index lists).
//!
//! # Method
//!
//! The pattern of `A` is the union of the structural non-zeros of M, C and K (an entry is
//! structural if its exact expression is not identically zero; in either triangle, so the
//! pattern is symmetric). Its graph has the coordinates as nodes and an edge per off-diagonal
//! non-zero. Minimum degree repeatedly eliminates the node with the fewest remaining
//! neighbours (ties: fewer original neighbours — an axle before the body it hangs from —
//! then the lower index, so the order is deterministic) and joins its remaining neighbours
//! into a clique (the fill that elimination creates). The symbolic factorisation then walks
//! the permuted lower pattern column by column: column k of L has a row i > k for every
//! present (i, k), and eliminating k makes every (i, j) with i, j in that column present.

use super::{Derivation, SymMatrix};
use std::collections::BTreeSet;

/// The elimination order and fill pattern, computed once from the exact matrices.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EliminationPlan {
    /// `order[k]` is the coordinate eliminated k-th.
    pub order: Vec<usize>,
    /// Structural non-zeros (original indices, lower or diagonal `i ≥ j`) of M, C, K.
    pub mass: BTreeSet<(usize, usize)>,
    /// C pattern.
    pub damping: BTreeSet<(usize, usize)>,
    /// K pattern.
    pub stiffness: BTreeSet<(usize, usize)>,
    /// Entries of L (permuted indices, `i > j`), including fill.
    pub factor: BTreeSet<(usize, usize)>,
    /// Fill-in entries (permuted indices) not in the matrix pattern.
    pub fill: BTreeSet<(usize, usize)>,
}

fn pattern(m: &SymMatrix) -> BTreeSet<(usize, usize)> {
    let mut s = BTreeSet::new();
    for i in 0..m.rows {
        for j in 0..=i {
            if !m.get(i, j).is_zero() || !m.get(j, i).is_zero() {
                s.insert((i, j));
            }
        }
    }
    s
}

/// Minimum-degree order and symbolic factorisation of the model's dynamic stiffness.
pub fn elimination_plan(d: &Derivation) -> EliminationPlan {
    let n = d.coordinates.len();
    let (mass, damping, stiffness) = (pattern(&d.mass), pattern(&d.damping), pattern(&d.stiffness));
    let mut adj: Vec<BTreeSet<usize>> = vec![BTreeSet::new(); n];
    for &(i, j) in mass.iter().chain(&damping).chain(&stiffness) {
        if i != j {
            adj[i].insert(j);
            adj[j].insert(i);
        }
    }
    let original_degree: Vec<usize> = adj.iter().map(BTreeSet::len).collect();
    let mut remaining: BTreeSet<usize> = (0..n).collect();
    let mut order = Vec::with_capacity(n);
    // Ties go to the node with fewer original neighbours (an axle before the body it hangs
    // from), then to the lower index, so the order is deterministic.
    while let Some(&v) = remaining
        .iter()
        .min_by_key(|&&v| (adj[v].intersection(&remaining).count(), original_degree[v], v))
    {
        let nbrs: Vec<usize> = adj[v].intersection(&remaining).copied().collect();
        for &a in &nbrs {
            for &b in &nbrs {
                if a != b {
                    adj[a].insert(b);
                }
            }
        }
        remaining.remove(&v);
        order.push(v);
    }
    let mut pos = vec![0; n];
    for (k, &v) in order.iter().enumerate() {
        pos[v] = k;
    }
    // Permuted lower pattern of A, then symbolic elimination.
    let mut present: BTreeSet<(usize, usize)> = BTreeSet::new();
    for &(i, j) in mass.iter().chain(&damping).chain(&stiffness) {
        let (a, b) = (pos[i].max(pos[j]), pos[i].min(pos[j]));
        present.insert((a, b));
    }
    let original = present.clone();
    let mut factor = BTreeSet::new();
    for k in 0..n {
        let col: Vec<usize> = present
            .iter()
            .filter(|&&(i, j)| j == k && i > k)
            .map(|&(i, _)| i)
            .collect();
        for &i in &col {
            factor.insert((i, k));
            for &j in &col {
                if j <= i {
                    present.insert((i, j));
                }
            }
        }
    }
    let fill = present.difference(&original).copied().collect();
    EliminationPlan {
        order,
        mass,
        damping,
        stiffness,
        factor,
        fill,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::derive::derive;
    use crate::spec::load_file;

    fn plan_for(file: &str) -> (Vec<String>, EliminationPlan) {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../models")
            .join(file);
        let model = load_file(&path).expect("bundled model loads");
        let d = derive(&model).expect("derives");
        let names = d.coordinates.iter().map(|c| c.name.clone()).collect();
        (names, elimination_plan(&d))
    }

    #[test]
    fn tractor_eliminates_axles_first_and_fills_only_the_sprung_block() {
        let (names, plan) = plan_for("tractor_semitrailer.yaml");
        let first: Vec<&str> = plan.order[..6].iter().map(|&i| names[i].as_str()).collect();
        assert!(first.iter().all(|n| n.starts_with("axle_")), "order {first:?}");
        // The sprung block (last three eliminated) is dense already: no fill at all.
        assert!(plan.fill.is_empty(), "fill {:?}", plan.fill);
        // L has, per axle, its couplings to the sprung coordinates, plus the 3×3 block's lower part.
        let axle_entries = plan.factor.iter().filter(|&&(_, j)| j < 6).count();
        let block_entries = plan.factor.iter().filter(|&&(_, j)| j >= 6).count();
        assert_eq!(block_entries, 3);
        // Tractor axles touch bounce and pitch of the tractor (2 each); trailer axles touch the
        // tractor bounce and pitch and the trailer pitch through the fifth wheel (3 each).
        assert_eq!(axle_entries, 3 * 2 + 3 * 3);
    }

    #[test]
    fn quarter_car_plan() {
        let (_, plan) = plan_for("quarter_car.yaml");
        assert_eq!(plan.order.len(), 2);
        assert_eq!(plan.factor.len(), 1);
    }
}
