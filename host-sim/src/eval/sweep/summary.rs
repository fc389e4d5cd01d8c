//! The summary statistics of a sweep, per dataset and setting label, computed from the compact cell
//! results only ([`crate::eval::sweep::result`]), `summary.csv`, and `settings.csv` (each label of
//! the summary with its typed columns, [`Label::columns`]).
//!
//! For a setting (a summary label such as `large k=2 full`) and its runs (every cell carrying the
//! label: targets × repeats, and source sets for the small-library labels):
//!
//! - `start`, `final`: mean ± std (population) over the runs of the reward of the initial mean
//!   (`reward_of_mean[0]`) and of the final mean (`final_reward`);
//! - `it95`: per run, the first iteration whose reward of the mean closes 95 % of the run's own
//!   improvement from start to final (0 when the run got worse; what
//!   [`crate::learn::episodic::iterations_to_95`] computes); mean ± std;
//! - `it_to_baseline`: per run, the first iteration whose reward of the mean reaches the *baseline
//!   level* of its target, the mean final reward (after the last iteration) of the
//!   [`Label::LARGE_BASELINE`] runs of that target, i.e. over the baseline's repeats; a run that never does
//!   counts as the plan's budget of iterations (a stopped run's too). Mean ± std, and the share
//!   of runs that reached it;
//! - `baseline_it_to_baseline`: the same for the baseline runs themselves, the baseline's own
//!   iterations to its level; `it_to_baseline_ratio` = `it_to_baseline / baseline_it_to_baseline`
//!   (ratio of the means) and `samples_saved_vs_baseline` = `1 - ratio`;
//! - `curve_it95`: the iteration at which the mean curve (mean over runs of the reward of the mean
//!   per iteration, its last point the mean final reward) closes 95 % of its own improvement;
//! - the mean curve's band (figures only, not in `summary.csv`): per iteration, the half-width of
//!   the 95 % confidence interval of the mean over the runs, the runs clustered by target (the
//!   repeats and source sets of one target share it), [`ci95_of_mean`];
//! - `failed_share`: failed rollouts over all rollouts of the runs' iterations.
//!
//! A run that a stop rule ended early ([`crate::learn::StopRule`]: fewer iterations than the plan)
//! holds its final mean for the rest of the budget: its curve goes on at its final reward, so
//! `it95`, the iterations to the baseline level and the mean curve read it as they read a run of
//! the whole budget (and as `docs/results/stop-rule.py` reads runs it holds).
//!
//! **Uses:** [`crate::eval::sweep::result`], [`crate::eval::sweep::label`]; nothing else of
//! `eval::sweep`.

use crate::eval::sweep::label::{self, Label};
use crate::eval::sweep::result::CellResult;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;

/// One finished cell as the summary sees it.
#[derive(Debug, Clone, Copy)]
pub struct Run<'a> {
    /// Dataset name.
    pub dataset: &'a str,
    /// Target task.
    pub target: usize,
    /// Repeat, 0-based.
    pub repeat: usize,
    /// Summary labels of the cell.
    pub labels: &'a [Label],
    /// Its compact result.
    pub result: &'a CellResult,
}

/// Mean and (population) standard deviation; `NaN`s for no values.
pub fn mean_std(xs: &[f64]) -> (f64, f64) {
    if xs.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = xs.len() as f64;
    let m = xs.iter().sum::<f64>() / n;
    let v = xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / n;
    (m, v.sqrt())
}

/// The two-sided 95 % quantile of Student's t with `df` degrees of freedom; the normal 1.96 above
/// 30 (NaN for 0).
pub fn t95(df: usize) -> f64 {
    const T: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    match df {
        0 => f64::NAN,
        1..=30 => T[df - 1],
        _ => 1.96,
    }
}

/// The half-width of the 95 % confidence interval of the mean of the values of `xs` (each with
/// its cluster, here the target): the cluster-robust standard error of the mean over the `C`
/// clusters, `sqrt(C / (C - 1) sum_c (S_c - n_c m)^2) / N` with `S_c` a cluster's sum and `n_c` its
/// count, times [`t95`] of `C - 1` degrees of freedom. With equal clusters this is the standard
/// error of the clusters' means. NaN with fewer than two clusters.
pub fn ci95_of_mean(xs: &[(usize, f64)]) -> f64 {
    let n = xs.len() as f64;
    let clusters: BTreeSet<usize> = xs.iter().map(|(c, _)| *c).collect();
    let c = clusters.len();
    if c < 2 {
        return f64::NAN;
    }
    let m = xs.iter().map(|(_, x)| x).sum::<f64>() / n;
    let sq: f64 = clusters
        .iter()
        .map(|&k| {
            let (sum, count) = xs
                .iter()
                .filter(|(ck, _)| *ck == k)
                .fold((0.0, 0.0), |(s, n), (_, x)| (s + x, n + 1.0));
            (sum - count * m).powi(2)
        })
        .sum();
    let cf = c as f64;
    t95(c - 1) * (cf / (cf - 1.0) * sq).sqrt() / n
}

/// The first index of `curve` at or above `level`.
pub fn first_reaching(curve: &[f64], level: f64) -> Option<usize> {
    curve.iter().position(|&r| r >= level)
}

/// The reward of the mean of a run at iteration `i` (0: the start): after the run's last iteration
/// (after a stop rule ended it, or at the plan's `iterations`, the final point) the reward of the
/// mean it ended with, which it holds for the rest of the budget.
fn held_at(result: &CellResult, i: usize) -> f64 {
    result
        .reward_of_mean
        .get(i)
        .copied()
        .unwrap_or(result.final_reward)
}

/// The first index of `curve` (its point 0 the start) that closes 95 % of the improvement from
/// `curve[0]` to `final_reward`; 0 when there is no improvement, `curve.len()` when no point
/// reaches it (the final point, after the last iteration, always does).
pub fn it95(curve: &[f64], final_reward: f64) -> usize {
    let Some(&start) = curve.first() else {
        return 0;
    };
    if final_reward <= start {
        return 0;
    }
    first_reaching(curve, start + 0.95 * (final_reward - start)).unwrap_or(curve.len())
}

/// One row of `summary.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct SummaryRow {
    /// Dataset.
    pub dataset: String,
    /// Setting label.
    pub label: Label,
    /// Runs aggregated.
    pub runs: usize,
    /// Distinct targets among them.
    pub targets: usize,
    /// Distinct repeats among them.
    pub repeats: usize,
    /// Start reward (reward of the initial mean): mean, std.
    pub start: (f64, f64),
    /// Final reward: mean, std.
    pub final_reward: (f64, f64),
    /// Iterations to 95 % of the run's own improvement: mean, std.
    pub it95: (f64, f64),
    /// Iterations to reach the target's baseline level: mean, std.
    pub it_to_baseline: (f64, f64),
    /// Share of the runs that reached the baseline level.
    pub reached_baseline: f64,
    /// The baseline runs' own mean iterations to reach their level.
    pub baseline_it: f64,
    /// `it_to_baseline.0 / baseline_it`.
    pub ratio: f64,
    /// `1 - ratio`: the samples saved against the baseline.
    pub saved: f64,
    /// Iteration at which the mean curve closes 95 % of its improvement.
    pub curve_it95: usize,
    /// Failed rollouts over all rollouts.
    pub failed_share: f64,
    /// Mean reward of the mean per iteration `0..=iterations` (the last point: the final reward)
    /// and the half-width of its 95 % confidence interval, the runs clustered by target
    /// ([`ci95_of_mean`]; NaN for runs of one target).
    pub curve: Vec<(f64, f64)>,
}

/// The summary rows, per dataset (in the order given) and setting label (sorted as printed).
/// `iterations` and `samples` are the plan's.
pub fn summarise(
    datasets: &[String],
    iterations: usize,
    samples: usize,
    runs: &[Run<'_>],
) -> Vec<SummaryRow> {
    let mut rows = Vec::new();
    for ds in datasets {
        let of_ds: Vec<&Run<'_>> = runs.iter().filter(|r| r.dataset == ds).collect();
        let labels: BTreeMap<String, Label> = of_ds
            .iter()
            .flat_map(|r| r.labels.iter().map(|l| (l.to_string(), *l)))
            .collect();
        let level = |target: usize| -> f64 {
            let xs: Vec<f64> = of_ds
                .iter()
                .filter(|r| r.target == target && r.labels.contains(&Label::LARGE_BASELINE))
                .map(|r| r.result.final_reward)
                .collect();
            mean_std(&xs).0
        };
        // per run: iterations to the baseline level (None: no level for its target)
        let to_level = |r: &Run<'_>| -> Option<(f64, bool)> {
            let level = level(r.target);
            (!level.is_nan()).then(|| {
                match (0..iterations).find(|&i| held_at(r.result, i) >= level) {
                    Some(i) => (i as f64, true),
                    None => (iterations as f64, false),
                }
            })
        };
        let with = |label: &Label| -> Vec<&Run<'_>> {
            of_ds
                .iter()
                .copied()
                .filter(|r| r.labels.contains(label))
                .collect()
        };
        let baseline_it = {
            let xs: Vec<f64> = with(&Label::LARGE_BASELINE)
                .iter()
                .filter_map(|r| to_level(r))
                .map(|(i, _)| i)
                .collect();
            mean_std(&xs).0
        };
        for label in labels.values() {
            let rs = with(label);
            let reach: Vec<(f64, bool)> = rs.iter().filter_map(|r| to_level(r)).collect();
            rows.push(summary_row(
                ds,
                *label,
                &rs,
                &reach,
                baseline_it,
                iterations,
                samples,
            ));
        }
    }
    rows
}

/// The row of one setting `label` of dataset `ds` over its runs `rs`: `reach` holds each run's
/// iterations to its target's baseline level and whether it got there, `baseline_it` the
/// baseline's own mean.
fn summary_row(
    ds: &str,
    label: Label,
    rs: &[&Run<'_>],
    reach: &[(f64, bool)],
    baseline_it: f64,
    iterations: usize,
    samples: usize,
) -> SummaryRow {
    let n = rs.len();
    let start: Vec<f64> = rs.iter().map(|r| r.result.reward_of_mean[0]).collect();
    let fin: Vec<f64> = rs.iter().map(|r| r.result.final_reward).collect();
    let it95s: Vec<f64> = rs
        .iter()
        .map(|r| it95(&r.result.reward_of_mean, r.result.final_reward) as f64)
        .collect();
    let its: Vec<f64> = reach.iter().map(|(i, _)| *i).collect();
    let it_to_baseline = mean_std(&its);
    let reached_baseline = if reach.is_empty() {
        f64::NAN
    } else {
        reach.iter().filter(|(_, ok)| *ok).count() as f64 / reach.len() as f64
    };
    let ratio = if baseline_it > 0.0 {
        it_to_baseline.0 / baseline_it
    } else {
        f64::NAN
    };
    let curve: Vec<(f64, f64)> = (0..=iterations)
        .map(|i| {
            let xs: Vec<(usize, f64)> = rs
                .iter()
                .map(|r| (r.target, held_at(r.result, i)))
                .collect();
            let values: Vec<f64> = xs.iter().map(|(_, x)| *x).collect();
            (mean_std(&values).0, ci95_of_mean(&xs))
        })
        .collect();
    let means: Vec<f64> = curve.iter().map(|c| c.0).collect();
    let curve_it95 = match means.split_last() {
        Some((last, head)) => it95(head, *last),
        None => 0,
    };
    let failed: usize = rs
        .iter()
        .map(|r| r.result.failed.iter().sum::<usize>())
        .sum();
    let rollouts = rs.iter().map(|r| r.result.iterations()).sum::<usize>() * (samples + 1);
    SummaryRow {
        dataset: ds.to_string(),
        label,
        runs: n,
        targets: rs.iter().map(|r| r.target).collect::<BTreeSet<_>>().len(),
        repeats: rs.iter().map(|r| r.repeat).collect::<BTreeSet<_>>().len(),
        start: mean_std(&start),
        final_reward: mean_std(&fin),
        it95: mean_std(&it95s),
        it_to_baseline,
        reached_baseline,
        baseline_it,
        ratio,
        saved: 1.0 - ratio,
        curve_it95,
        failed_share: if rollouts > 0 {
            failed as f64 / rollouts as f64
        } else {
            f64::NAN
        },
        curve,
    }
}

/// The header of `summary.csv`: the columns of earlier versions first, the newer ones appended.
pub const SUMMARY_HEADER: &str = "dataset,setting,runs,start_mean,start_std,final_mean,final_std,\
it95_mean,it95_std,it_to_baseline_final,samples_saved_vs_baseline,targets,repeats,\
it_to_baseline_std,reached_baseline,baseline_it_to_baseline,it_to_baseline_ratio,curve_it95,\
failed_share";

/// A CSV field as RFC 4180 writes it: in double quotes (inner ones doubled) when it holds a comma,
/// a quote or a line break, else as it is. The ablation's labels (`large k=2 full [iw, average]`)
/// hold a comma.
fn csv_field(s: &str) -> std::borrow::Cow<'_, str> {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\"")).into()
    } else {
        s.into()
    }
}

/// `summary.csv`.
pub fn summary_csv(rows: &[SummaryRow]) -> String {
    let mut csv = format!("{SUMMARY_HEADER}\n");
    for r in rows {
        let _ = writeln!(
            csv,
            "{},{},{},{:.6},{:.6},{:.6},{:.6},{:.3},{:.3},{:.3},{:.4},{},{},{:.3},{:.4},{:.3},{:.4},{},{:.6}",
            csv_field(&r.dataset),
            csv_field(&r.label.to_string()),
            r.runs,
            r.start.0,
            r.start.1,
            r.final_reward.0,
            r.final_reward.1,
            r.it95.0,
            r.it95.1,
            r.it_to_baseline.0,
            r.saved,
            r.targets,
            r.repeats,
            r.it_to_baseline.1,
            r.reached_baseline,
            r.baseline_it,
            r.ratio,
            r.curve_it95,
            r.failed_share
        );
    }
    csv
}

/// `settings.csv`: every setting label of `rows` once, sorted as printed (the order of a
/// dataset's rows in `summary.csv`), with its typed columns ([`label::COLUMNS`]).
pub fn settings_csv(rows: &[SummaryRow]) -> String {
    let labels: BTreeMap<String, Label> = rows
        .iter()
        .map(|r| (r.label.to_string(), r.label))
        .collect();
    let mut csv = format!("setting,{}\n", label::COLUMNS.join(","));
    for (text, label) in &labels {
        let mut line = csv_field(text).into_owned();
        for value in label.columns() {
            line.push(',');
            line.push_str(&csv_field(&value));
        }
        let _ = writeln!(csv, "{line}");
    }
    csv
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::WEIGHTS;
    use crate::eval::experiment::{CombineRule, Init};
    use crate::eval::sweep::label::Library;
    use crate::learn::episodic::{self, IterationRecord};

    fn result(curve: &[f64], final_reward: f64, failed: usize) -> CellResult {
        CellResult {
            format: String::new(),
            version: 1,
            cell: String::new(),
            fingerprint: String::new(),
            reward_of_mean: curve.to_vec(),
            mean_reward: curve.to_vec(),
            failed: vec![failed; curve.len()],
            final_reward,
            init_mean: vec![0.0; WEIGHTS],
            init_std: vec![0.0; WEIGHTS],
            final_mean: vec![0.0; WEIGHTS],
            checksum: String::new(),
        }
    }

    #[test]
    fn it95_is_the_learners() {
        let cases: [(&[f64], f64); 5] = [
            (&[-10.0, -5.0, -1.4, -1.0], -1.0),
            (&[-1.0, -2.0], -3.0),
            (&[-3.0, -2.9, -2.8], -1.0),
            (&[-2.0], -2.0),
            (&[-2.0, -1.0, -1.5], -1.2),
        ];
        for (curve, fin) in cases {
            let records: Vec<IterationRecord> = curve
                .iter()
                .enumerate()
                .map(|(i, &r)| IterationRecord {
                    iteration: i,
                    mean_reward: r,
                    reward_of_mean: r,
                    best_sample: r,
                    eta: 1.0,
                    kl: 0.1,
                    failed: 0,
                })
                .collect();
            assert_eq!(
                Some(it95(curve, fin)),
                episodic::iterations_to_95(&records, fin),
                "{curve:?} -> {fin}"
            );
        }
        assert_eq!(it95(&[-10.0, -5.0, -1.4, -1.0], -1.0), 2);
    }

    /// Splits one CSV line as RFC 4180 reads it (quoted fields, doubled inner quotes).
    fn rfc4180_fields(line: &str) -> Vec<String> {
        let (mut fields, mut field, mut quoted) = (Vec::new(), String::new(), false);
        let mut chars = line.chars().peekable();
        while let Some(c) = chars.next() {
            match (c, quoted) {
                ('"', true) if chars.peek() == Some(&'"') => {
                    field.push('"');
                    chars.next();
                }
                ('"', _) => quoted = !quoted,
                (',', false) => fields.push(std::mem::take(&mut field)),
                _ => field.push(c),
            }
        }
        fields.push(field);
        fields
    }

    #[test]
    fn the_band_is_the_clustered_95_percent_interval_of_the_mean() {
        // two targets of two runs each: cluster means 1 and 3, mean 2; the standard error of the
        // two cluster means is 1, times t(1 df) = 12.706
        let xs = [(1, 0.5), (1, 1.5), (2, 2.0), (2, 4.0)];
        assert!((ci95_of_mean(&xs) - 12.706).abs() < 1e-12);
        // equal values within each target: only the targets' spread counts
        let same = [(1, 1.0), (1, 1.0), (2, 3.0), (2, 3.0)];
        assert!((ci95_of_mean(&same) - 12.706).abs() < 1e-12);
        // one target: no interval
        assert!(ci95_of_mean(&[(1, 1.0), (1, 2.0)]).is_nan());
        // unequal clusters: sqrt(C/(C-1) sum (S_c - n_c m)^2) / N by hand
        let xs = [(1, 1.0), (2, 2.0), (2, 4.0), (3, 0.0)];
        let m = 7.0 / 4.0;
        let sq: f64 = [1.0 - m, 6.0 - 2.0 * m, 0.0 - m]
            .iter()
            .map(|d| d * d)
            .sum();
        let expected = 4.303 * (1.5 * sq).sqrt() / 4.0;
        assert!((ci95_of_mean(&xs) - expected).abs() < 1e-12);
        assert!((t95(9) - 2.262).abs() < 1e-12 && t95(31) == 1.96 && t95(0).is_nan());
    }

    #[test]
    fn a_label_with_a_comma_or_a_quote_stays_one_field() {
        assert_eq!(csv_field("large k=2 full"), "large k=2 full");
        assert_eq!(csv_field("a, b"), "\"a, b\"");
        assert_eq!(csv_field("say \"x\""), "\"say \"\"x\"\"\"");
        let row = |label: Label| SummaryRow {
            dataset: "A".into(),
            label,
            runs: 2,
            targets: 1,
            repeats: 2,
            start: (-2.0, 0.1),
            final_reward: (-1.0, 0.2),
            it95: (3.0, 1.0),
            it_to_baseline: (2.0, 0.5),
            reached_baseline: 1.0,
            baseline_it: 4.0,
            ratio: 0.5,
            saved: 0.5,
            curve_it95: 3,
            failed_share: 0.0,
            curve: vec![(-2.0, 0.1), (-1.0, 0.2)],
        };
        let full2 = Label::transfer(Library::Large, 2, Init::Full);
        let labels = [
            full2.with_variant("iw", CombineRule::Average),
            full2.with_variant("ml", CombineRule::Mixture),
        ];
        let rows = [row(labels[0]), row(labels[1])];
        let csv = summary_csv(&rows);
        let columns = SUMMARY_HEADER.split(',').count();
        for (line, label) in csv.lines().skip(1).zip(labels) {
            let fields = rfc4180_fields(line);
            assert_eq!(fields.len(), columns, "{line}");
            assert_eq!(fields[1], label.to_string());
            assert_eq!(fields[2], "2");
        }
        // and settings.csv: the label in one field, then its columns
        let settings = settings_csv(&rows);
        assert_eq!(
            settings,
            "setting,library,library_size,k,init,estimator,combine\n\
             \"large k=2 full [iw, average]\",large,,2,full,iw,average\n\
             \"large k=2 full [ml, mixture]\",large,,2,full,ml,mixture\n"
        );
    }

    /// `settings.csv` holds each label of the summary once, in the summary's order of a dataset,
    /// whichever datasets hold it.
    #[test]
    fn settings_hold_each_label_of_the_summary_once() {
        let lb = vec![Label::LARGE_BASELINE];
        let lp = vec![
            Label::transfer(Library::Large, 1, Init::Partial),
            Label::transfer(Library::Small(1), 1, Init::Partial),
        ];
        let (b, p) = (
            result(&[-3.0, -2.0], -1.0, 0),
            result(&[-2.0, -1.5], -1.2, 0),
        );
        let run = |dataset, labels, result| Run {
            dataset,
            target: 1,
            repeat: 0,
            labels,
            result,
        };
        let runs = [
            run("A", &lb, &b),
            run("A", &lp, &p),
            run("B", &lb, &b),
            run("B", &lp, &p),
        ];
        let rows = summarise(&["A".to_string(), "B".to_string()], 2, 3, &runs);
        assert_eq!(rows.len(), 6);
        assert_eq!(
            settings_csv(&rows),
            "setting,library,library_size,k,init,estimator,combine\n\
             large baseline,large,,,baseline,,\n\
             large k=1 partial,large,,1,partial,,\n\
             small N=1 k=1 partial,small,1,1,partial,,\n"
        );
        let summary_order: Vec<String> = rows[..3].iter().map(|r| r.label.to_string()).collect();
        let settings = settings_csv(&rows);
        let settings_order: Vec<&str> = settings
            .lines()
            .skip(1)
            .map(|l| l.split(',').next().unwrap())
            .collect();
        assert_eq!(summary_order, settings_order);
    }

    #[test]
    fn statistics_by_hand() {
        let lb = vec![Label::LARGE_BASELINE];
        let lp = vec![Label::transfer(Library::Large, 1, Init::Partial)];
        // baseline of target 1: finals -1.0 and -2.0 -> level -1.5
        let b0 = result(&[-3.0, -2.0, -1.6, -1.4], -1.0, 1);
        let b1 = result(&[-3.0, -2.5, -2.2, -2.1], -2.0, 0);
        // partial: reaches -1.5 at iteration 1, the other never (counts 4)
        let p0 = result(&[-1.6, -1.5, -1.2, -1.1], -1.0, 0);
        let p1 = result(&[-1.9, -1.8, -1.7, -1.6], -1.6, 2);
        let run = |labels, repeat, result| Run {
            dataset: "A",
            target: 1,
            repeat,
            labels,
            result,
        };
        let runs = [
            run(&lb, 0, &b0),
            run(&lb, 1, &b1),
            run(&lp, 0, &p0),
            run(&lp, 1, &p1),
        ];
        let rows = summarise(&["A".to_string()], 4, 3, &runs);
        assert_eq!(rows.len(), 2);
        let (base, part) = (&rows[0], &rows[1]);
        assert_eq!(base.label, Label::LARGE_BASELINE);
        // baseline runs: -1.4 >= -1.5 at iteration 3; the other never -> 4
        assert_eq!(base.it_to_baseline, (3.5, 0.5));
        assert_eq!(base.baseline_it, 3.5);
        assert_eq!(base.reached_baseline, 0.5);
        assert_eq!(part.it_to_baseline, (2.5, 1.5));
        assert_eq!(part.ratio, 2.5 / 3.5);
        assert!((part.saved - (1.0 - 2.5 / 3.5)).abs() < 1e-15);
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(close(part.start.0, -1.75) && close(part.start.1, 0.15));
        assert!(close(part.final_reward.0, -1.3));
        assert_eq!((part.runs, part.targets, part.repeats), (2, 1, 2));
        // the mean curve: -1.75, -1.65, -1.45, -1.35, final -1.3: 95 % of 0.45 -> -1.3225 at 4
        assert_eq!(part.curve.len(), 5);
        assert_eq!(part.curve_it95, 4);
        assert_eq!(part.failed_share, 8.0 / (2.0 * 4.0 * 4.0));
        let csv = summary_csv(&rows);
        assert!(csv.starts_with(SUMMARY_HEADER));
        assert_eq!(csv.lines().count(), 3);
        assert_eq!(
            csv.lines().nth(1).unwrap().split(',').count(),
            SUMMARY_HEADER.split(',').count()
        );
    }

    /// A run a stop rule ended (fewer iterations than the plan) reads as the run of the whole
    /// budget that holds its final mean: its curve padded with its final reward, by hand.
    #[test]
    fn a_stopped_run_reads_as_the_held_run() {
        let lb = vec![Label::LARGE_BASELINE];
        let lp = vec![Label::transfer(Library::Large, 1, Init::Partial)];
        let base = result(&[-3.0, -2.0, -1.8, -1.7, -1.6, -1.55], -1.5, 0);
        // stopped after iteration 1: its mean then reaches -1.4, the baseline level -1.5 (its
        // final), which the curve itself never does
        let stopped = result(&[-2.0, -1.9], -1.4, 1);
        let held = result(&[-2.0, -1.9, -1.4, -1.4, -1.4, -1.4], -1.4, 1);
        let run = |labels, result| Run {
            dataset: "A",
            target: 1,
            repeat: 0,
            labels,
            result,
        };
        let rows = |r| summarise(&["A".to_string()], 6, 3, &[run(&lb, &base), run(&lp, r)]);
        let (s, h) = (rows(&stopped), rows(&held));
        let (s, h) = (&s[1], &h[1]);
        // reached at iteration 2, the first iteration of the held mean (not "never": 6)
        assert_eq!(s.it_to_baseline, (2.0, 0.0));
        assert_eq!(s.reached_baseline, 1.0);
        assert_eq!(s.it_to_baseline, h.it_to_baseline);
        assert_eq!(s.reached_baseline, h.reached_baseline);
        // 95 % of the improvement 0.6 (-1.43) first at iteration 2, as held
        assert_eq!(it95(&stopped.reward_of_mean, stopped.final_reward), 2);
        assert_eq!(s.it95, h.it95);
        // the same curve, bit for bit (the band of runs of one target is NaN in both)
        let bits = |c: &[(f64, f64)]| -> Vec<(u64, u64)> {
            c.iter().map(|(m, b)| (m.to_bits(), b.to_bits())).collect()
        };
        assert_eq!(bits(&s.curve), bits(&h.curve));
        assert!(s.curve.iter().all(|(_, b)| b.is_nan()));
        assert_eq!(s.curve_it95, h.curve_it95);
        // its failed rollouts over the rollouts it made: 2 iterations x 4
        assert_eq!(s.failed_share, 2.0 / 8.0);
        // a stopped run below the level has not reached it: the budget, as for a full run
        let low = result(&[-2.0, -1.9], -1.6, 0);
        assert_eq!(rows(&low)[1].it_to_baseline, (6.0, 0.0));
        assert_eq!(rows(&low)[1].reached_baseline, 0.0);
    }
}
