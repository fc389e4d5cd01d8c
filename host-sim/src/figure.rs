//! Figures of learning runs and sweeps, drawn with [`crate::plot`].
//!
//! - `curve.svg` of a run: reward of the mean, mean and best sample reward per iteration.
//! - `workspace.svg` of a run: the paper's Figure 5 for one run — top, the workspace with the desired
//!   object path `T*`, the object path achieved by the final mean, and the end-effector paths of the
//!   initial and the final mean; bottom, the initial search space's standard deviation per parameter
//!   (bars) and how far learning moved each parameter (dots).
//! - sweep figures: mean reward per iteration with a ±1 std band per setting (the paper's Figures 2,
//!   3 and 4), and Figure 5's qualitative picture (every repeat of one target, per initialisation).

use crate::experiment::{Init, RunResult, Setup};
use crate::learn::episodic::{IterationRecord, State};
use crate::plot::{self, Arm, Bars, PALETTE, Polyline, Rgb, Series, Workspace};
use crate::sim::rollout::{Rollout, Scene};
use crate::sim::{dataset, scene};
use crate::sweep::{CellResult, Plan, SummaryRow};
use crate::{JOINTS, WEIGHTS};
use anyhow::Result;
use std::path::Path;

const DESIRED: Rgb = [214, 39, 40];
const OBJECT: Rgb = [90, 30, 30];
const EFFECTOR: Rgb = [31, 119, 180];
const EFFECTOR_INIT: Rgb = [130, 180, 235];
const WORKSPACE_PX: (u32, u32) = (700, 900);

fn series(label: &str, color: Rgb, values: impl Iterator<Item = (f64, f64)>) -> Series {
    let (mean, std): (Vec<f64>, Vec<f64>) = values.unzip();
    let has_band = std.iter().any(|s| *s > 0.0);
    Series {
        label: label.to_string(),
        color,
        x: (0..mean.len()).map(|i| i as f64).collect(),
        mean,
        std: has_band.then_some(std),
        dashed: false,
    }
}

fn curve_series(records: &[IterationRecord]) -> Vec<Series> {
    vec![
        series(
            "reward of the mean",
            PALETTE[0],
            records.iter().map(|r| (r.reward_of_mean, 0.0)),
        ),
        series(
            "mean sample reward",
            PALETTE[1],
            records.iter().map(|r| (r.mean_reward, 0.0)),
        ),
        series(
            "best sample",
            PALETTE[2],
            records.iter().map(|r| (r.best_sample, 0.0)),
        ),
    ]
}

fn stds(state: &State) -> Result<Vec<f64>> {
    let c = state.init_cov()?;
    Ok((0..WEIGHTS).map(|i| c[(i, i)].sqrt()).collect())
}

/// The pusher's arm in pose `q`, for a workspace panel: the links (4 px) and the open gripper (2 px),
/// the base at the origin.
pub fn arm(q: &[f64; JOINTS], color: Rgb) -> Arm {
    let pts = scene::forward(q);
    let th = scene::link_angles(q)[JOINTS - 1];
    let (s, c) = th.sin_cos();
    let e = pts[3];
    let half = scene::GRIPPER_GAP / 2.0 + scene::FINGER_THICKNESS / 2.0;
    let side = |k: f64, fwd: f64| [e[0] + fwd * c - k * half * s, e[1] + fwd * s + k * half * c];
    Arm {
        strokes: vec![
            (vec![pts[0], pts[1], pts[2], e], 4),
            (
                vec![
                    side(1.0, scene::FINGER_LENGTH),
                    side(1.0, 0.0),
                    side(-1.0, 0.0),
                    side(-1.0, scene::FINGER_LENGTH),
                ],
                2,
            ),
        ],
        base: [0.0, 0.0],
        color,
    }
}

fn view_of(lines: &[Polyline], arm: Option<[f64; 3]>) -> [[f64; 2]; 2] {
    let arm_pts = arm.map(|q| scene::forward(&q).to_vec()).unwrap_or_default();
    let pts = lines
        .iter()
        .flat_map(|l| l.points.iter().copied())
        .chain(arm_pts);
    plot::fit_view(pts, 0.12, (WORKSPACE_PX.0, WORKSPACE_PX.1 * 2 / 3))
}

/// `curve.svg` and `workspace.svg` of one run; `last` is the rollout of the final mean in `scene`.
///
/// # Errors
/// When a figure cannot be drawn or written.
pub fn run_figures(
    dir: &Path,
    setup: &Setup,
    result: &RunResult,
    scene: &Scene,
    last: &Rollout,
) -> Result<()> {
    let title = format!(
        "{}-{} {} (sources {:?})",
        setup.dataset, setup.target, setup.init, result.selected
    );
    plot::line_chart_svg(
        &dir.join("curve.svg"),
        &title,
        "iteration",
        "reward (-cost)",
        &curve_series(&result.state.records),
        (800, 500),
    )?;
    let init = scene.rollout(&result.state.init_mean()?);
    let fin = last;
    let target = &dataset::library_ref(setup.dataset)?[setup.target - 1].descriptor;
    let lines = vec![
        Polyline::new(target.to_vec(), DESIRED)
            .dashed()
            .labelled("desired object path T*"),
        Polyline::new(fin.object.clone(), OBJECT).labelled("object, final mean"),
        Polyline::new(init.effector.clone(), EFFECTOR_INIT)
            .dashed()
            .labelled("end effector, initial mean"),
        Polyline::new(fin.effector.clone(), EFFECTOR).labelled("end effector, final mean"),
    ];
    let start = init.ticks.first().map(|t| t.joints);
    let ws = Workspace {
        title,
        reach: scene::REACH,
        arms: start.iter().map(|q| arm(q, [70, 70, 70])).collect(),
        view: Some(view_of(&lines, start)),
        lines,
        ..Workspace::default()
    };
    let moved = (0..WEIGHTS)
        .map(|i| (result.state.mean[i] - result.state.init_mean[i]).abs())
        .collect();
    let bars = Bars {
        title: "initial search std per parameter (bars), |final - initial mean| (dots)".into(),
        values: stds(&result.state)?,
        marks: moved,
    };
    plot::workspace_bars_svg(&dir.join("workspace.svg"), &[(ws, bars)], WORKSPACE_PX)
}

/// The demo's combined learning curve.
///
/// # Errors
/// When the figure cannot be written.
pub fn demo_figure(out: &Path, runs: &[(Init, Vec<IterationRecord>)]) -> Result<()> {
    let s: Vec<Series> = runs
        .iter()
        .enumerate()
        .map(|(i, (init, recs))| {
            series(
                &init.to_string(),
                PALETTE[i],
                recs.iter().map(|r| (r.reward_of_mean, 0.0)),
            )
        })
        .collect();
    plot::line_chart_svg(
        &out.join("curves.svg"),
        "demo: reward of the mean",
        "iteration",
        "reward (-cost)",
        &s,
        (800, 500),
    )
}

/// The sweep's figures per dataset: the large-library curves (Figure 2), the small-library curves
/// (Figure 3, paper preset), all source sets by k (Figure 4, paper preset) and Figure 5.
///
/// # Errors
/// When a figure cannot be written.
pub fn sweep_figures(
    dir: &Path,
    plan: &Plan,
    results: &[CellResult<'_>],
    rows: &[SummaryRow],
) -> Result<()> {
    for ds in &plan.datasets {
        let pick = |prefix: &str| -> Vec<Series> {
            rows.iter()
                .filter(|r| r.dataset == *ds && r.label.starts_with(prefix))
                .enumerate()
                .map(|(i, r)| {
                    series(
                        &r.label,
                        PALETTE[i % PALETTE.len()],
                        r.curve.iter().copied(),
                    )
                })
                .collect()
        };
        // (file, prefix of the summary labels, what the figure shows); empty groups are skipped
        let figures = [
            ("fig2-large-library", "large", "large library (N = 9)"),
            ("fig3-small-library", "small", "small libraries (N = k)"),
            (
                "fig4-all-source-sets",
                "all",
                "all source sets (N in {1, 2, 9})",
            ),
        ];
        for (file, prefix, what) in figures {
            let series = pick(prefix);
            if !series.is_empty() {
                plot::line_chart_svg(
                    &dir.join(format!("{file}-{ds}.svg")),
                    &format!("dataset {ds}: {what}, mean reward of the mean ± std over runs"),
                    "iteration",
                    "reward (-cost)",
                    &series,
                    (1000, 600),
                )?;
            }
        }
        figure5(dir, ds, results)?;
    }
    Ok(())
}

/// Figure 5: for the first target of the sweep, the end-effector (light) and object (dark) paths of
/// every repeat's final mean, per initialisation (large library, k = 2 for the transfers), above the
/// initial search std per parameter.
fn figure5(dir: &Path, ds: &str, results: &[CellResult<'_>]) -> Result<()> {
    let dataset: dataset::Dataset = ds.parse()?;
    let Some(first) = results.iter().find(|r| r.cell.setup.dataset == dataset) else {
        return Ok(());
    };
    let target = first.cell.setup.target;
    let scene = Scene::new(dataset);
    let desired = &dataset::library_ref(dataset)?[target - 1].descriptor;
    let groups = [
        ("large baseline", "baseline"),
        ("large k=2 partial", "partial k=2"),
        ("large k=2 full", "full k=2"),
    ];
    let mut columns = Vec::new();
    let mut all_lines = Vec::new();
    for (label, name) in groups {
        let runs: Vec<&CellResult<'_>> = results
            .iter()
            .filter(|r| {
                r.cell.setup.dataset == dataset
                    && r.cell.setup.target == target
                    && r.cell.labels.iter().any(|l| l == label)
            })
            .collect();
        let mut lines = vec![
            Polyline::new(desired.to_vec(), DESIRED)
                .dashed()
                .labelled("desired T*"),
        ];
        let mut std = Vec::new();
        for (n, r) in runs.iter().enumerate() {
            let ro: Rollout = scene.rollout(&r.state.mean()?);
            let (mut e, mut o) = (
                Polyline::new(ro.effector, EFFECTOR_INIT).opacity(0.8),
                Polyline::new(ro.object, OBJECT),
            );
            if n == 0 {
                (e, o) = (
                    e.labelled("end effector, learned"),
                    o.labelled("object, learned"),
                );
            }
            lines.push(e);
            lines.push(o);
            std = stds(&r.state)?;
        }
        all_lines.extend(lines.iter().cloned());
        let bars = Bars {
            title: format!("{name}: initial search std"),
            values: std,
            marks: Vec::new(),
        };
        columns.push((
            Workspace {
                title: format!("{ds}-{target} {name}"),
                reach: scene::REACH,
                lines,
                ..Workspace::default()
            },
            bars,
        ));
    }
    let view = view_of(&all_lines, None);
    for (ws, _) in &mut columns {
        ws.view = Some(view);
    }
    plot::workspace_bars_svg(
        &dir.join(format!("fig5-qualitative-{ds}.svg")),
        &columns,
        (560, 840),
    )
}
