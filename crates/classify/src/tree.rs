//! A CART decision tree grown by linfa-trees (Gini), flattened into our own node array.
//!
//! Flattening buys three things: prediction without ndarray allocations, a model format of
//! our own, and deterministic leaves: linfa picks a leaf's class from a `HashMap` (arbitrary on
//! ties), so the leaf class counts are recomputed here and ties go to the lower class index.

use linfa::prelude::*;
use linfa_trees::{DecisionTree, TreeNode};
use ndarray::{Array1, Array2};
use serde::{Deserialize, Serialize};

use crate::error::{ClassifyError, Result};

/// Hyper-parameters of the decision tree.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct TreeConfig {
    /// Maximal depth (≥ 1).
    pub max_depth: usize,
    /// Minimal number of samples in a leaf (≥ 1).
    pub min_samples_leaf: usize,
}

impl Default for TreeConfig {
    fn default() -> Self {
        Self {
            max_depth: 12,
            min_samples_leaf: 1,
        }
    }
}

impl TreeConfig {
    /// Checks the hyper-parameters.
    pub fn check(&self) -> Result<()> {
        if self.max_depth == 0 {
            return Err(ClassifyError::InvalidParameter {
                name: "tree.max_depth",
                value: "0".into(),
                reason: "must be at least 1",
            });
        }
        if self.min_samples_leaf == 0 {
            return Err(ClassifyError::InvalidParameter {
                name: "tree.min_samples_leaf",
                value: "0".into(),
                reason: "must be at least 1",
            });
        }
        Ok(())
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
enum Node {
    /// `x[feature] < threshold` goes left (linfa's convention).
    Split {
        feature: usize,
        threshold: f64,
        left: usize,
        right: usize,
    },
    /// Class scores (training-sample fractions) and the class chosen.
    Leaf { class: usize, scores: Vec<f64> },
}

/// A fitted decision tree on standardised features. Scores are the class fractions of the
/// training samples in the leaf.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TreeModel {
    nodes: Vec<Node>,
}

impl TreeModel {
    pub(crate) fn fit(
        cfg: &TreeConfig,
        x: &[f64],
        d: usize,
        labels: &[usize],
        n_classes: usize,
    ) -> Result<Self> {
        let n = labels.len();
        let records = Array2::from_shape_vec((n, d), x.to_vec()).map_err(linfa::Error::from)?;
        let targets: Array1<usize> = labels.iter().copied().collect();
        let ds = linfa::DatasetBase::new(records, targets);
        let tree = DecisionTree::params()
            .max_depth(Some(cfg.max_depth))
            .min_weight_leaf(cfg.min_samples_leaf as f32)
            .min_weight_split(2.0 * cfg.min_samples_leaf as f32)
            .check()?
            .fit(&ds)?;
        // Flatten, breadth-first.
        let mut nodes = Vec::new();
        let mut queue: std::collections::VecDeque<(&TreeNode<f64, usize>, usize)> =
            std::collections::VecDeque::new();
        nodes.push(Node::Leaf {
            class: 0,
            scores: Vec::new(),
        });
        queue.push_back((tree.root_node(), 0));
        while let Some((node, at)) = queue.pop_front() {
            let children = node.children();
            match (node.is_leaf(), children[0], children[1]) {
                (false, Some(l), Some(r)) => {
                    let (feature, threshold, _) = node.split();
                    let (left, right) = (nodes.len(), nodes.len() + 1);
                    for _ in 0..2 {
                        nodes.push(Node::Leaf {
                            class: 0,
                            scores: Vec::new(),
                        });
                    }
                    nodes[at] = Node::Split {
                        feature,
                        threshold,
                        left,
                        right,
                    };
                    queue.push_back((l, left));
                    queue.push_back((r, right));
                }
                _ => {
                    let class = node.prediction().unwrap_or(0);
                    nodes[at] = Node::Leaf {
                        class,
                        scores: vec![0.0; n_classes],
                    };
                }
            }
        }
        let mut model = Self { nodes };
        // Recount leaves from the training rows.
        for (row, &l) in x.chunks_exact(d).zip(labels) {
            let leaf = model.leaf_index(row);
            if let Node::Leaf { scores, .. } = &mut model.nodes[leaf] {
                scores[l] += 1.0;
            }
        }
        for node in &mut model.nodes {
            if let Node::Leaf { class, scores } = node {
                let total: f64 = scores.iter().sum();
                if total > 0.0 {
                    scores.iter_mut().for_each(|s| *s /= total);
                    *class = (0..n_classes)
                        .max_by(|&a, &b| scores[a].total_cmp(&scores[b]).then(b.cmp(&a)))
                        .unwrap_or(*class);
                } else {
                    scores[*class] = 1.0;
                }
            }
        }
        Ok(model)
    }

    fn leaf_index(&self, z: &[f64]) -> usize {
        let mut at = 0;
        // The node array is a tree (validated), so this walk ends within nodes.len() steps.
        for _ in 0..self.nodes.len() {
            match &self.nodes[at] {
                Node::Split {
                    feature,
                    threshold,
                    left,
                    right,
                } => {
                    at = if z[*feature] < *threshold {
                        *left
                    } else {
                        *right
                    }
                }
                Node::Leaf { .. } => break,
            }
        }
        at
    }

    /// Number of nodes (splits and leaves).
    pub fn n_nodes(&self) -> usize {
        self.nodes.len()
    }

    pub(crate) fn predict_std(&self, z: &[f64]) -> (usize, Vec<f64>) {
        match &self.nodes[self.leaf_index(z)] {
            Node::Leaf { class, scores } => (*class, scores.clone()),
            // Unreachable for a validated tree; answer "first class, no confidence".
            Node::Split { .. } => (0, Vec::new()),
        }
    }

    pub(crate) fn validate(&self, n_features: usize, n_classes: usize) -> Result<()> {
        let n = self.nodes.len();
        // Children must point strictly forward (breadth-first order), which rules out cycles.
        let ok = n > 0
            && self.nodes.iter().enumerate().all(|(i, node)| match node {
                Node::Split {
                    feature,
                    threshold,
                    left,
                    right,
                } => {
                    *feature < n_features
                        && threshold.is_finite()
                        && *left > i
                        && *right > i
                        && *left < n
                        && *right < n
                }
                Node::Leaf { class, scores } => {
                    *class < n_classes
                        && scores.len() == n_classes
                        && scores.iter().all(|s| s.is_finite())
                }
            });
        if ok {
            Ok(())
        } else {
            Err(ClassifyError::CorruptModel {
                reason: "decision-tree nodes are inconsistent".into(),
            })
        }
    }
}
