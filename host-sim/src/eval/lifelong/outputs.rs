//! What a lifelong run writes: `lifelong.csv`, the summary and the figure of cumulative rollouts.
//!
//! **May use:** [`super::plan`], [`super::summary`], [`crate::plot`].

use super::plan::Plan;
use super::summary::{OrderSummary, TaskResult};
use crate::plot::{self, PALETTE, Series};
use anyhow::Result;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

pub(super) fn write_outputs(
    out: &Path,
    plan: &Plan,
    results: &[TaskResult],
    summaries: &[OrderSummary],
) -> Result<()> {
    let opt = |v: Option<usize>| v.map_or_else(|| "never".to_string(), |n| n.to_string());
    let mut csv = String::from(
        "dataset,order,position,task,library,sources,level,lifelong_rollouts,baseline_rollouts,\
         lifelong_start,lifelong_final,baseline_start,baseline_final,demo_reward,fixed_level,\
         lifelong_fixed_rollouts,baseline_fixed_rollouts,budget,added\n",
    );
    for r in results {
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.dataset,
            r.order,
            r.position,
            r.task,
            r.library,
            r.sources
                .iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join(" "),
            r.level,
            r.lifelong_rollouts,
            r.baseline_rollouts,
            r.lifelong_start,
            r.lifelong_final,
            r.baseline_start,
            r.baseline_final,
            r.demo_reward,
            r.fixed_level,
            opt(r.lifelong_fixed),
            opt(r.baseline_fixed),
            r.budget,
            r.added
        );
    }
    crate::io::atomic::write(&out.join("lifelong.csv"), csv.as_bytes())?;
    let mut summary = String::from(
        "dataset,order,lifelong_rollouts,baseline_rollouts,ratio,lifelong_final,baseline_final,\
         lifelong_fixed_rollouts,baseline_fixed_rollouts,fixed_ratio,lifelong_unreached,\
         baseline_unreached\n",
    );
    for s in summaries {
        let _ = writeln!(
            summary,
            "{},{},{},{},{},{},{},{},{},{},{},{}",
            s.dataset,
            s.order,
            s.lifelong,
            s.baseline,
            s.ratio,
            s.lifelong_final,
            s.baseline_final,
            s.lifelong_fixed,
            s.baseline_fixed,
            s.fixed_ratio,
            s.lifelong_unreached,
            s.baseline_unreached
        );
    }
    crate::io::atomic::write(&out.join("summary.csv"), summary.as_bytes())?;
    for ds in &plan.datasets {
        figure(out, ds, plan, results)?;
    }
    Ok(())
}

/// `lifelong-<ds>.svg`: cumulative rollouts over tasks learned, lifelong and baseline, mean ± std
/// over the orders.
fn figure(out: &Path, ds: &str, plan: &Plan, results: &[TaskResult]) -> Result<PathBuf> {
    let n = plan.orders.iter().map(|o| o.tasks.len()).min().unwrap_or(0);
    let curve = |f: &dyn Fn(&TaskResult) -> usize| -> (Vec<f64>, Vec<f64>) {
        let per_order: Vec<Vec<f64>> = (1..=plan.orders.len())
            .map(|o| {
                let mut acc = 0.0;
                results
                    .iter()
                    .filter(|r| r.dataset == ds && r.order == o)
                    .take(n)
                    .map(|r| {
                        acc += f(r) as f64;
                        acc
                    })
                    .collect()
            })
            .collect();
        let m = per_order.len().max(1) as f64;
        (0..n)
            .map(|i| {
                let xs: Vec<f64> = per_order.iter().filter_map(|c| c.get(i).copied()).collect();
                let mean = xs.iter().sum::<f64>() / m;
                let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / m;
                (mean, var.sqrt())
            })
            .unzip()
    };
    let x: Vec<f64> = (1..=n).map(|i| i as f64).collect();
    let (lm, ls) = curve(&|r| r.lifelong_rollouts);
    let (bm, bs) = curve(&|r| r.baseline_rollouts);
    let path = out.join(format!("lifelong-{}.svg", ds.to_ascii_lowercase()));
    let svg = plot::line_chart_svg(
        &format!(
            "dataset {ds}: cumulative rollouts to each task's common reward level ({} orders)",
            plan.orders.len()
        ),
        "tasks learned",
        "cumulative rollouts",
        &[
            Series {
                label: format!(
                    "lifelong ({} transfer, k = {}, growing library)",
                    plan.init, plan.k
                ),
                color: PALETTE[0],
                x: x.clone(),
                mean: lm,
                std: Some(ls),
                dashed: false,
            },
            Series {
                label: "baseline (no transfer)".into(),
                color: PALETTE[1],
                x,
                mean: bm,
                std: Some(bs),
                dashed: true,
            },
        ],
        (900, 520),
    )?;
    crate::io::atomic::write(&path, svg.as_bytes())?;
    Ok(path)
}
