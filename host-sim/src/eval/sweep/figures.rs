//! What the sweep's figures show: Figures 2-5 of the paper from the summary rows, and Figure 5's
//! rollouts of the learned means; drawn by [`crate::eval::figure`].
//!
//! **May use:** [`super::plan`], [`super::cells`], [`super::summary`], [`super::result`],
//! [`crate::eval::figure`], [`crate::sim`].

use super::cells::{Cell, ablation_variants, estimator_tag};
use super::label::{Label, Library};
use super::plan::{Plan, Preset, plural};
use crate::eval::experiment::{CombineRule, Init};
use crate::eval::figure::{self, Curve, CurvePanel, QualitativeGroup, Role};
use crate::eval::sweep::result::CellResult;
use crate::eval::sweep::summary::SummaryRow;
use crate::io::skill_file::Estimator;
use crate::sim::dataset::{self, Dataset};
use crate::sim::rollout::Scene;
use anyhow::{Context, Result};

pub(super) fn dataset_name(d: Dataset) -> &'static str {
    match d {
        Dataset::A => "A",
        Dataset::B => "B",
    }
}

/// "10 targets × 5 repeats", "target 3 (straight right), 5 repeats".
fn over_runs(plan: &Plan, row: &SummaryRow) -> String {
    let repeats = plural(row.repeats, "repeat", "repeats");
    match plan.targets.as_slice() {
        [t] => format!(
            "target {t} ({}), {repeats}",
            dataset::TASK_TABLE.get(t - 1).map_or("?", |task| task.name)
        ),
        _ => format!("{} × {repeats}", plural(row.targets, "target", "targets")),
    }
}

/// The source sets per target and repeat of a row: "9 source sets", "the set of all nine".
fn sets_of(row: &SummaryRow) -> String {
    match row.runs / (row.targets * row.repeats).max(1) {
        1 => "1 source set".to_string(),
        n => format!("{n} source sets"),
    }
}

/// The figures of every dataset of the plan, as (file name, SVG).
pub(super) fn figures(
    plan: &Plan,
    all: &[Cell],
    results: &[&CellResult],
    rows: &[SummaryRow],
) -> Result<Vec<(String, Vec<u8>)>> {
    let mut files = Vec::new();
    for ds in &plan.datasets {
        let rows = Rows { rows, ds };
        files.extend(figure2(plan, &rows)?);
        files.extend(figure3(plan, &rows)?);
        files.extend(figure4(plan, &rows)?);
        files.extend(ablation(plan, &rows)?);
        files.extend(figure5(plan, all, results, ds)?);
    }
    Ok(files)
}

/// The summary rows of one dataset, looked up by label.
struct Rows<'a> {
    rows: &'a [SummaryRow],
    ds: &'a str,
}

/// The subtitle's start: what a curve of the sweep's figures shows.
const MEAN_OF: &str = "mean reward of the search mean over";

impl<'a> Rows<'a> {
    fn row(&self, label: &Label) -> Option<&'a SummaryRow> {
        self.rows
            .iter()
            .find(|r| r.dataset == self.ds && r.label == *label)
    }

    /// The curve of the row `label`, keyed `key`.
    fn curve(&self, label: &Label, key: &str, role: Role) -> Option<Curve<'a>> {
        self.row(label).map(|r| Curve {
            label: key.to_string(),
            role,
            points: &r.curve,
        })
    }
}

/// Figure 2: the large library, one panel per k.
fn figure2(plan: &Plan, rows: &Rows<'_>) -> Result<Vec<(String, Vec<u8>)>> {
    let ds = rows.ds;
    let panels: Vec<CurvePanel<'_>> = [1, 2, 9]
        .iter()
        .map(|k| CurvePanel {
            title: format!("k = {k}"),
            curves: [
                rows.curve(
                    &Label::transfer(Library::Large, *k, Init::Partial),
                    "partial transfer",
                    Role::Partial,
                ),
                rows.curve(
                    &Label::transfer(Library::Large, *k, Init::Full),
                    "full transfer",
                    Role::Full,
                ),
                rows.curve(
                    &Label::LARGE_BASELINE,
                    "baseline (no transfer)",
                    Role::Baseline,
                ),
            ]
            .into_iter()
            .flatten()
            .collect(),
        })
        .filter(|p| p.curves.iter().any(|c| c.role != Role::Baseline))
        .collect();
    let (false, Some(r)) = (
        panels.is_empty(),
        rows.row(&Label::transfer(Library::Large, 1, Init::Partial)),
    ) else {
        return Ok(Vec::new());
    };
    curve_figures(
        &format!("fig2-large-library-{ds}"),
        &format!("Dataset {ds}, large library (N = 9): k-NN picks k of the nine other skills"),
        &format!("{MEAN_OF} {}", over_runs(plan, r)),
        &panels,
        3,
    )
}

/// Figure 3: the small libraries N = k = 1 and N = k = 2.
fn figure3(plan: &Plan, rows: &Rows<'_>) -> Result<Vec<(String, Vec<u8>)>> {
    let ds = rows.ds;
    let panels: Vec<CurvePanel<'_>> = [1, 2]
        .iter()
        .filter_map(|k| {
            let (k, small) = (*k, Library::Small(*k));
            let r = rows.row(&Label::transfer(small, k, Init::Partial))?;
            Some(CurvePanel {
                title: format!("N = k = {k}: {} per target", sets_of(r)),
                curves: [
                    rows.curve(
                        &Label::transfer(small, k, Init::Partial),
                        "partial transfer",
                        Role::Partial,
                    ),
                    rows.curve(
                        &Label::transfer(small, k, Init::Full),
                        "full transfer",
                        Role::Full,
                    ),
                    rows.curve(
                        &Label::baseline(small),
                        "the source set's baseline",
                        Role::Baseline,
                    ),
                ]
                .into_iter()
                .flatten()
                .collect(),
            })
        })
        .collect();
    let (false, Some(r)) = (
        panels.is_empty(),
        rows.row(&Label::transfer(Library::Small(1), 1, Init::Partial)),
    ) else {
        return Ok(Vec::new());
    };
    curve_figures(
        &format!("fig3-small-library-{ds}"),
        &format!("Dataset {ds}, small libraries (N = k): no choice of source skills"),
        &format!(
            "{MEAN_OF} {} and every source set of the size",
            over_runs(plan, r)
        ),
        &panels,
        2,
    )
}

/// Figure 4: every source set, by k.
fn figure4(plan: &Plan, rows: &Rows<'_>) -> Result<Vec<(String, Vec<u8>)>> {
    let ds = rows.ds;
    let panels: Vec<CurvePanel<'_>> = [1, 2, 9]
        .iter()
        .filter_map(|k| {
            let r = rows.row(&Label::transfer(Library::All, *k, Init::Partial))?;
            Some(CurvePanel {
                title: format!("k = {k}: {} per target", sets_of(r)),
                curves: [
                    rows.curve(
                        &Label::transfer(Library::All, *k, Init::Partial),
                        "partial transfer",
                        Role::Partial,
                    ),
                    rows.curve(
                        &Label::transfer(Library::All, *k, Init::Full),
                        "full transfer",
                        Role::Full,
                    ),
                    rows.curve(
                        &Label::baseline(Library::All),
                        "baseline (every source set's)",
                        Role::Baseline,
                    ),
                ]
                .into_iter()
                .flatten()
                .collect(),
            })
        })
        .collect();
    let (false, Some(r)) = (
        panels.is_empty(),
        rows.row(&Label::transfer(Library::All, 1, Init::Partial)),
    ) else {
        return Ok(Vec::new());
    };
    curve_figures(
        &format!("fig4-all-source-sets-{ds}"),
        &format!("Dataset {ds}, all source sets (N in {{1, 2, 9}}) by k"),
        &format!(
            "{MEAN_OF} {} and every source set of k skills",
            over_runs(plan, r)
        ),
        &panels,
        3,
    )
}

/// The ablation: estimator x combination rule.
fn ablation(plan: &Plan, rows: &Rows<'_>) -> Result<Vec<(String, Vec<u8>)>> {
    let ds = rows.ds;
    let variants: Vec<(Label, String, Role)> = ablation_variants()
        .iter()
        .map(|(e, c)| {
            let tag = estimator_tag(e);
            let name = match e {
                Estimator::MaximumLikelihood { .. } => "maximum likelihood",
                _ => "inverse-Wishart",
            };
            (
                Label::transfer(Library::Large, 2, Init::Full).with_variant(tag, *c),
                format!("{name}, {c}"),
                Role::Variant {
                    color: if tag == "ml" { 3 } else { 0 },
                    dashed: *c == CombineRule::Average,
                },
            )
        })
        .collect();
    let curves: Vec<Curve<'_>> = variants
        .iter()
        .filter_map(|(label, key, role)| rows.curve(label, key, *role))
        .collect();
    let Some(first) = variants.iter().find_map(|(l, _, _)| rows.row(l)) else {
        return Ok(Vec::new());
    };
    curve_figures(
        &format!("fig6-ablation-{ds}"),
        &format!("Dataset {ds}, ablation: full transfer with k = 2, large library"),
        &format!(
            "the library's covariance estimator x how the two covariances combine; \
             {MEAN_OF} {}",
            over_runs(plan, first)
        ),
        &[CurvePanel {
            title: String::new(),
            curves,
        }],
        1,
    )
}

fn svg(name: String, text: String) -> (String, Vec<u8>) {
    (name, text.into_bytes())
}

/// A curve figure twice: `STEM.svg`, the paper's view of the first [`figure::PAPER_VIEW`]
/// iterations, and `STEM-all.svg`, every iteration of the plan.
fn curve_figures(
    stem: &str,
    title: &str,
    subtitle: &str,
    panels: &[CurvePanel<'_>],
    columns: usize,
) -> Result<Vec<(String, Vec<u8>)>> {
    let view = figure::PAPER_VIEW;
    Ok(vec![
        svg(
            format!("{stem}.svg"),
            figure::curve_panels(
                title,
                &format!("{subtitle}; iterations 0-{view}, as in the paper (all: {stem}-all.svg)"),
                panels,
                columns,
                Some(view),
            )?,
        ),
        svg(
            format!("{stem}-all.svg"),
            figure::curve_panels(
                title,
                &format!("{subtitle}; every iteration"),
                panels,
                columns,
                None,
            )?,
        ),
    ])
}

/// Figure 5's columns: (column name, summary label) per initialisation.
fn figure5_groups(plan: &Plan) -> Vec<(String, Label)> {
    let large = |init| Label::transfer(Library::Large, 2, init);
    match plan.preset {
        Preset::Ablation => ablation_variants()
            .iter()
            .map(|(e, c)| {
                (
                    format!("full k=2, {}, {c}", estimator_tag(e)),
                    large(Init::Full).with_variant(estimator_tag(e), *c),
                )
            })
            .collect(),
        _ => vec![
            ("baseline".to_string(), Label::LARGE_BASELINE),
            ("partial k=2".to_string(), large(Init::Partial)),
            ("full k=2".to_string(), large(Init::Full)),
        ],
    }
}

/// The cells Figure 5 of dataset `ds` shows, per column: the plan's first target, every repeat.
fn figure5_cells(plan: &Plan, all: &[Cell], ds: &str) -> Vec<(String, Vec<usize>)> {
    let Some(&target) = plan.targets.first() else {
        return Vec::new();
    };
    figure5_groups(plan)
        .into_iter()
        .map(|(name, label)| {
            let idx = all
                .iter()
                .enumerate()
                .filter(|(_, c)| {
                    dataset_name(c.setup.dataset) == ds
                        && c.target == target
                        && c.labels.contains(&label)
                })
                .map(|(i, _)| i)
                .collect::<Vec<usize>>();
            (name, idx)
        })
        .filter(|(_, idx)| !idx.is_empty())
        .collect()
}

/// The rollouts `aggregate` makes for Figure 5 of every dataset (the distinct initial means and
/// every final mean of its columns; a baseline's initial mean differs per repeat, a transfer's
/// does not).
pub fn aggregate_rollouts(plan: &Plan, all: &[Cell]) -> usize {
    plan.datasets
        .iter()
        .map(|ds| {
            figure5_cells(plan, all, ds)
                .iter()
                .map(|(_, idx)| {
                    let baselines = idx
                        .iter()
                        .filter(|&&i| all[i].setup.init == Init::Baseline)
                        .count();
                    idx.len() + if baselines > 0 { baselines } else { 1 }
                })
                .sum::<usize>()
        })
        .sum()
}

fn figure5(
    plan: &Plan,
    all: &[Cell],
    results: &[&CellResult],
    ds: &str,
) -> Result<Option<(String, Vec<u8>)>> {
    let columns = figure5_cells(plan, all, ds);
    let Some(&target) = plan.targets.first() else {
        return Ok(None);
    };
    if columns.is_empty() {
        return Ok(None);
    }
    let dataset: Dataset = ds.parse()?;
    let groups: Vec<QualitativeGroup> = columns
        .iter()
        .map(|(name, idx)| QualitativeGroup {
            name: name.clone(),
            init_means: idx.iter().map(|&i| results[i].init_mean.clone()).collect(),
            final_means: idx.iter().map(|&i| results[i].final_mean.clone()).collect(),
            init_std: results[idx[0]].init_std.clone(),
        })
        .collect();
    let skills = dataset::library_ref(dataset)?;
    let skill = skills
        .get(target - 1)
        .with_context(|| format!("task {target} has no library skill"))?;
    let solution: Vec<f64> = skill.promp.mean().iter().copied().collect();
    let name = dataset::TASK_TABLE.get(target - 1).map_or("?", |t| t.name);
    let repeats = columns.iter().map(|(_, i)| i.len()).max().unwrap_or(0);
    let text = figure::qualitative(
        &format!("Dataset {ds}, target {target} ({name}): what each initialisation learns"),
        &format!(
            "the final mean of every run ({}) on the large library; below, the initial search space",
            plural(repeats, "repeat", "repeats")
        ),
        &Scene::new(dataset),
        &skill.descriptor,
        &solution,
        &groups,
    )?;
    Ok(Some(svg(format!("fig5-qualitative-{ds}.svg"), text)))
}
