//! Figures of learning runs and sweeps, drawn with [`crate::plot`] from plain data: learning
//! records and states ([`crate::learn`]), the pusher's rollouts ([`crate::sim`]) and titles. What to
//! draw is chosen by the caller ([`crate::eval::experiment::run_into`] for a run,
//! [`crate::eval::sweep::aggregate`] for a sweep), so this module uses neither of them.
//!
//! - `curve.svg` of a run: reward of the mean, mean and best sample reward per iteration.
//! - `workspace.svg` of a run: the paper's Figure 5 for one run — top, the workspace with the desired
//!   object path `T*`, the object path achieved by the final mean, and the end-effector paths of the
//!   initial and the final mean; bottom, the initial search space's standard deviation per parameter
//!   (bars) and how far learning moved each parameter (dots).
//! - sweep figures: mean reward per iteration with a ±1 std band per setting (the paper's Figures 2,
//!   3 and 4), and Figure 5's qualitative picture (every repeat of one target, per initialisation).

use crate::learn::episodic::{IterationRecord, State};
use crate::plot::{self, Arm, Bars, PALETTE, Polyline, Rgb, Series, Workspace};
use crate::sim::rollout::{Rollout, Scene};
use crate::sim::scene;
use crate::{HostDescriptor, JOINTS, WEIGHTS};
use anyhow::Result;
use std::fmt::Display;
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
    let c = state.init_cov::<WEIGHTS>()?;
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

/// `curve.svg` and `workspace.svg` of one run, titled `title`: `state` is the run's final state,
/// `target` the desired object path `T*` and `last` the rollout of the final mean in `scene`.
///
/// # Errors
/// When a figure cannot be drawn or written.
pub fn run_figures(
    dir: &Path,
    title: &str,
    target: &HostDescriptor,
    state: &State,
    scene: &Scene,
    last: &Rollout,
) -> Result<()> {
    let title = title.to_string();
    plot::line_chart_svg(
        &dir.join("curve.svg"),
        &title,
        "iteration",
        "reward (-cost)",
        &curve_series(&state.records),
        (800, 500),
    )?;
    let init = scene.rollout(&state.init_mean()?);
    let fin = last;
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
        .map(|i| (state.mean[i] - state.init_mean[i]).abs())
        .collect();
    let bars = Bars {
        title: "initial search std per parameter (bars), |final - initial mean| (dots)".into(),
        values: stds(state)?,
        marks: moved,
    };
    plot::workspace_bars_svg(&dir.join("workspace.svg"), &[(ws, bars)], WORKSPACE_PX)
}

/// The demo's combined learning curve: one labelled run per entry.
///
/// # Errors
/// When the figure cannot be written.
pub fn demo_figure(out: &Path, runs: &[(impl Display, Vec<IterationRecord>)]) -> Result<()> {
    let s: Vec<Series> = runs
        .iter()
        .enumerate()
        .map(|(i, (label, recs))| {
            series(
                &label.to_string(),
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

/// A figure of learning curves (the sweep's Figures 2, 3 and 4): per labelled curve, the mean reward
/// of the mean per iteration and its std over runs.
///
/// # Errors
/// When the figure cannot be written.
pub fn curves_figure(path: &Path, title: &str, curves: &[(&str, &[(f64, f64)])]) -> Result<()> {
    let series: Vec<Series> = curves
        .iter()
        .enumerate()
        .map(|(i, (label, curve))| series(label, PALETTE[i % PALETTE.len()], curve.iter().copied()))
        .collect();
    plot::line_chart_svg(
        path,
        title,
        "iteration",
        "reward (-cost)",
        &series,
        (1000, 600),
    )
}

/// Figure 5: one column per group of runs (`(name, final states)`) of target `title` (`A-3`): the
/// end-effector (light) and object (dark) paths of every run's final mean in `scene`, with the
/// desired path `desired`, above the initial search std per parameter (of the group's last run).
///
/// # Errors
/// When a state is malformed or the figure cannot be written.
pub fn figure5(
    path: &Path,
    title: &str,
    scene: &Scene,
    desired: &HostDescriptor,
    groups: &[(&str, Vec<&State>)],
) -> Result<()> {
    let mut columns = Vec::new();
    let mut all_lines = Vec::new();
    for (name, runs) in groups {
        let mut lines = vec![
            Polyline::new(desired.to_vec(), DESIRED)
                .dashed()
                .labelled("desired T*"),
        ];
        let mut std = Vec::new();
        for (n, state) in runs.iter().enumerate() {
            let ro: Rollout = scene.rollout(&state.mean()?);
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
            std = stds(state)?;
        }
        all_lines.extend(lines.iter().cloned());
        let bars = Bars {
            title: format!("{name}: initial search std"),
            values: std,
            marks: Vec::new(),
        };
        columns.push((
            Workspace {
                title: format!("{title} {name}"),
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
    plot::workspace_bars_svg(path, &columns, (560, 840))
}
