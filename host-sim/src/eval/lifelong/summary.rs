//! A task's result ([`TaskResult`]: both runs and where they met) and the summary of a lifelong
//! run: per dataset and order, the cumulative rollouts of both arms and
//! their ratio ([`summarise`], [`mean_ratio`]).
//!
//! **May use:** [`crate::eval::experiment`] (a run's result).

use serde::Serialize;

/// Per dataset and order: the cumulative rollouts and their ratio.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OrderSummary {
    /// Dataset.
    pub dataset: String,
    /// Order number (1-based).
    pub order: usize,
    /// Total rollouts of the lifelong runs until each reached its level.
    pub lifelong: usize,
    /// The same for the baseline runs.
    pub baseline: usize,
    /// `lifelong / baseline`.
    pub ratio: f64,
    /// Mean final reward of the lifelong runs.
    pub lifelong_final: f64,
    /// Mean final reward of the baseline runs.
    pub baseline_final: f64,
    /// Total rollouts of the lifelong runs until each reached its task's fixed level, a run that
    /// never did counted as its whole budget.
    pub lifelong_fixed: usize,
    /// The same for the baseline runs.
    pub baseline_fixed: usize,
    /// `lifelong_fixed / baseline_fixed`. Runs that never reached the level count as their whole
    /// budget, so with such runs on both sides this is neither an upper nor a lower bound.
    pub fixed_ratio: f64,
    /// Lifelong runs that never reached the fixed level.
    pub lifelong_unreached: usize,
    /// Baseline runs that never reached the fixed level.
    pub baseline_unreached: usize,
}

/// Per dataset and order: totals, ratio and mean final rewards.
pub fn summarise(results: &[TaskResult]) -> Vec<OrderSummary> {
    let mut keys: Vec<(String, usize)> = results
        .iter()
        .map(|r| (r.dataset.clone(), r.order))
        .collect();
    keys.dedup();
    keys.into_iter()
        .map(|(dataset, order)| {
            let rs: Vec<&TaskResult> = results
                .iter()
                .filter(|r| r.dataset == dataset && r.order == order)
                .collect();
            let n = rs.len().max(1) as f64;
            let lifelong = rs.iter().map(|r| r.lifelong_rollouts).sum::<usize>();
            let baseline = rs.iter().map(|r| r.baseline_rollouts).sum::<usize>();
            let fixed = |f: &dyn Fn(&TaskResult) -> Option<usize>| -> (usize, usize) {
                rs.iter().fold((0, 0), |(sum, missed), r| match f(r) {
                    Some(n) => (sum + n, missed),
                    None => (sum + r.budget, missed + 1),
                })
            };
            let (lifelong_fixed, lifelong_unreached) = fixed(&|r| r.lifelong_fixed);
            let (baseline_fixed, baseline_unreached) = fixed(&|r| r.baseline_fixed);
            OrderSummary {
                dataset,
                order,
                lifelong,
                baseline,
                ratio: lifelong as f64 / baseline.max(1) as f64,
                lifelong_final: rs.iter().map(|r| r.lifelong_final).sum::<f64>() / n,
                baseline_final: rs.iter().map(|r| r.baseline_final).sum::<f64>() / n,
                lifelong_fixed,
                baseline_fixed,
                fixed_ratio: lifelong_fixed as f64 / baseline_fixed.max(1) as f64,
                lifelong_unreached,
                baseline_unreached,
            }
        })
        .collect()
}

/// Mean over a dataset's orders of `ratio` (e.g. [`OrderSummary::ratio`]).
pub fn mean_ratio(
    summaries: &[OrderSummary],
    dataset: &str,
    ratio: impl Fn(&OrderSummary) -> f64,
) -> Option<f64> {
    let rs: Vec<f64> = summaries
        .iter()
        .filter(|s| s.dataset == dataset)
        .map(ratio)
        .collect();
    (!rs.is_empty()).then(|| rs.iter().sum::<f64>() / rs.len() as f64)
}

/// One task of one order: both runs and where they met.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TaskResult {
    /// Dataset.
    pub dataset: String,
    /// Order number (1-based).
    pub order: usize,
    /// Position in the order (1-based).
    pub position: usize,
    /// The task.
    pub task: usize,
    /// The library's size when the task was learned.
    pub library: usize,
    /// The sources k-NN chose (library ids).
    pub sources: Vec<usize>,
    /// The common reward level: the lower final reward.
    pub level: f64,
    /// Rollouts of the lifelong run until its mean reached the level.
    pub lifelong_rollouts: usize,
    /// Rollouts of the baseline run until its mean reached the level.
    pub baseline_rollouts: usize,
    /// Reward of the lifelong run's initial mean.
    pub lifelong_start: f64,
    /// Reward of its learned mean.
    pub lifelong_final: f64,
    /// Reward of the baseline run's initial mean.
    pub baseline_start: f64,
    /// Reward of its learned mean.
    pub baseline_final: f64,
    /// Reward of the task's demonstrated skill on the task.
    pub demo_reward: f64,
    /// The fixed level ([`fixed_level`](super::fixed_level)).
    pub fixed_level: f64,
    /// Rollouts of the lifelong run until its mean reached the fixed level (`None`: never).
    pub lifelong_fixed: Option<usize>,
    /// The same for the baseline run.
    pub baseline_fixed: Option<usize>,
    /// Rollouts of a whole run (what a run that never reached a level is counted as).
    pub budget: usize,
    /// Whether the learned skill joined the library (not when the pusher refuses it or it
    /// duplicates a skill there).
    pub added: bool,
}
