//! Figures of learning runs and sweeps, drawn with [`crate::plot`] from plain data: learning
//! records and states ([`crate::learn`]), the pusher's rollouts ([`crate::sim`]) and titles. What to
//! draw is chosen by the caller (`eval::experiment::run_into` for a run,
//! `eval::sweep::aggregate` for a sweep), so this module uses neither of them.
//!
//! - `curve.svg` of a run: reward of the mean, mean and best sample reward per iteration.
//! - `workspace.svg` of a run: the paper's Figure 5 for one run — top, the workspace with the desired
//!   object path `T*`, the object path achieved by the final mean, and the end-effector paths of the
//!   initial and the final mean; bottom, the initial search space's standard deviation per parameter
//!   (bars) and how far learning moved each parameter (dots).
//! - sweep figures ([`curve_panels`], [`qualitative`]), rendered to SVG text for the sweep to write:
//!   mean reward per iteration with a light band per setting, the 95 % confidence interval of the
//!   mean (runs clustered by target), in panels on one y range with the key below them (the
//!   paper's Figures 2, 3 and 4), and Figure 5's qualitative picture (every repeat of one target,
//!   per initialisation, with the initial search space).

use crate::io::atomic;
use crate::learn::episodic::{IterationRecord, State};
use crate::plot::{self, Arm, Bars, PALETTE, Polyline, Rgb, Series, Workspace};
use crate::sim::rollout::{Rollout, Scene};
use crate::sim::scene;
use crate::{HostDescriptor, JOINTS, WEIGHTS};
use anyhow::{Context, Result};
use std::fmt::Display;
use std::path::Path;

const DESIRED: Rgb = [214, 39, 40];
const OBJECT: Rgb = [90, 30, 30];
const EFFECTOR: Rgb = [31, 119, 180];
const EFFECTOR_INIT: Rgb = [130, 180, 235];
const EFFECTOR_LEARNED: Rgb = [110, 170, 230];
const WORKSPACE_PX: (u32, u32) = (700, 900);
/// One column of the sweep's Figure 5 (px).
const QUALITATIVE_PX: (u32, u32) = (520, 840);

fn series(label: &str, color: Rgb, values: impl Iterator<Item = (f64, f64)>) -> Series {
    let (mean, std): (Vec<f64>, Vec<f64>) = values.unzip();
    // no band where it is undefined (an interval over runs of one target)
    let std: Vec<f64> = std
        .into_iter()
        .map(|d| if d.is_nan() { 0.0 } else { d })
        .collect();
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
    let curves = curve_series(&state.records);
    let curve = plot::line_chart_svg_in(
        &title,
        "iteration",
        "reward (-cost)",
        &curves,
        (800, 500),
        focus(&curves),
    )?;
    atomic::write(&dir.join("curve.svg"), curve.as_bytes())?;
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
    let svg = plot::workspace_bars_svg(&[(ws, bars)], WORKSPACE_PX)?;
    atomic::write(&dir.join("workspace.svg"), svg.as_bytes())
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
    let svg = plot::line_chart_svg_in(
        "demo: reward of the mean",
        "iteration",
        "reward (-cost)",
        &s,
        (800, 500),
        focus(&s),
    )?;
    atomic::write(&out.join("curves.svg"), svg.as_bytes())
}

/// The y range of a run's learning-curve chart, as for the sweep's figures: every point from
/// iteration [`FOCUS_FROM`] on (from a quarter of the run when it is shorter than 40 iterations),
/// so that the start and an early spike (a wide search's first iterations) do not squash the rest;
/// earlier points are cut at the chart's edge.
fn focus(series: &[Series]) -> Option<(f64, f64)> {
    let last = series
        .iter()
        .flat_map(|s| s.x.last().copied())
        .fold(0.0, f64::max);
    let refs: Vec<&Series> = series.iter().collect();
    plot::focus_range(&refs, (FOCUS_FROM as f64).min((last / 4.0).ceil()), last)
}

/// The role of a curve in a sweep figure; it fixes the colour and the dash, the same in every
/// figure: partial transfer solid blue, full transfer dashed orange, the baseline solid grey.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// Partial transfer.
    Partial,
    /// Full transfer.
    Full,
    /// The baseline.
    Baseline,
    /// One of several variants (the ablation): a palette colour, solid or dashed.
    Variant {
        /// Palette index.
        color: usize,
        /// Dashed.
        dashed: bool,
    },
}

impl Role {
    fn style(self) -> (Rgb, bool) {
        match self {
            Self::Partial => (PALETTE[0], false),
            Self::Full => (PALETTE[1], true),
            Self::Baseline => ([100, 100, 100], false),
            Self::Variant { color, dashed } => (PALETTE[color % PALETTE.len()], dashed),
        }
    }
}

/// A curve of a sweep figure: its key label, role, and mean ± std per iteration.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve<'a> {
    /// Label in the key (curves of the same label share one key entry).
    pub label: String,
    /// Colour and dash.
    pub role: Role,
    /// Mean and std per iteration `0..`.
    pub points: &'a [(f64, f64)],
}

/// One panel of curves.
#[derive(Debug, Clone, PartialEq)]
pub struct CurvePanel<'a> {
    /// Panel title (`k = 2`).
    pub title: String,
    /// Its curves.
    pub curves: Vec<Curve<'a>>,
}

/// Opacity of the confidence bands of the sweep's curve figures: light enough to see every mean
/// through three overlapping bands.
pub const BAND_OPACITY: f64 = 0.12;

/// The first iteration whose points the y range of a sweep's curve figure covers: the start and
/// the first steep iterations of a far start (the mean of nine skills, the baseline) lie far
/// below the plateaus whose differences the paper's claims are about, and would squash them.
pub const FOCUS_FROM: usize = 10;

/// The iterations the paper's figures show (it runs 200 and plots 80).
pub const PAPER_VIEW: usize = 80;

/// A figure of learning-curve panels (the sweep's Figures 2, 3 and 4, and the ablation) as SVG
/// text: `columns` panels per row on one shared y range, integer iteration ticks, the key below.
/// The x axis shows iterations `0..=shown` (`None`: every iteration); the y range covers every
/// curve and band from iteration [`FOCUS_FROM`] to the last shown, and earlier points below it are
/// cut at the edge.
///
/// # Errors
/// When a curve holds non-finite values or drawing fails.
pub fn curve_panels(
    title: &str,
    subtitle: &str,
    panels: &[CurvePanel<'_>],
    columns: usize,
    shown: Option<usize>,
) -> Result<String> {
    let mut key: Vec<plot::KeyEntry> = Vec::new();
    let panels: Vec<plot::Panel> = panels
        .iter()
        .map(|p| plot::Panel {
            title: p.title.clone(),
            series: p
                .curves
                .iter()
                .map(|c| {
                    let (color, dashed) = c.role.style();
                    let mut s = series(&c.label, color, c.points.iter().copied());
                    s.dashed = dashed;
                    if !key.iter().any(|k| k.label == c.label) {
                        key.push(plot::KeyEntry::of(&s));
                    }
                    s
                })
                .collect(),
        })
        .collect();
    if !key.is_empty() {
        key.push(plot::KeyEntry {
            label: "band: 95 % confidence interval of the mean (runs clustered by target)".into(),
            color: [100, 100, 100],
            mark: plot::Mark::Swatch {
                opacity: BAND_OPACITY * 2.0,
            },
        });
    }
    let width = match columns {
        0 | 1 => 820,
        2 => 560,
        _ => 440,
    };
    let last = panels
        .iter()
        .flat_map(|p| p.series.iter().map(|s| s.x.len()))
        .max()
        .unwrap_or(1)
        .saturating_sub(1);
    let shown = shown.map_or(last, |n| n.min(last));
    let all: Vec<&Series> = panels.iter().flat_map(|p| &p.series).collect();
    let y_range = plot::focus_range(&all, FOCUS_FROM.min(shown) as f64, shown as f64);
    plot::panel_chart_svg(&plot::PanelChart {
        title: title.to_string(),
        subtitle: subtitle.to_string(),
        x_label: "iteration".into(),
        y_label: "reward of the mean (-cost)".into(),
        panels,
        columns,
        panel_px: (width, 380),
        band_opacity: BAND_OPACITY,
        integer_x: true,
        x_range: Some((0.0, shown.max(1) as f64)),
        y_range,
        key,
    })
}

/// One column of the sweep's Figure 5: the runs of one initialisation of one target.
#[derive(Debug, Clone, PartialEq)]
pub struct QualitativeGroup {
    /// Column title (`full k=2`).
    pub name: String,
    /// The runs' initial search means.
    pub init_means: Vec<Vec<f64>>,
    /// The runs' final search means.
    pub final_means: Vec<Vec<f64>>,
    /// The initial search std per parameter (of the first run; the same for every repeat of a
    /// transfer).
    pub init_std: Vec<f64>,
}

fn weights(v: &[f64]) -> Result<nalgebra::SVector<f64, WEIGHTS>> {
    anyhow::ensure!(
        v.len() == WEIGHTS,
        "a mean of {} weights, expected {WEIGHTS}",
        v.len()
    );
    Ok(nalgebra::SVector::from_iterator(v.iter().copied()))
}

/// The rollouts a [`qualitative`] figure of `groups` makes: every distinct initial mean and every
/// final mean.
pub fn qualitative_rollouts(groups: &[QualitativeGroup]) -> usize {
    groups
        .iter()
        .map(|g| distinct(&g.init_means).len() + g.final_means.len())
        .sum()
}

fn distinct(means: &[Vec<f64>]) -> Vec<&Vec<f64>> {
    let mut out: Vec<&Vec<f64>> = Vec::new();
    for m in means {
        if !out.contains(&m) {
            out.push(m);
        }
    }
    out
}

/// Figure 5 of a sweep as SVG text: one column per group of runs of one target — above, the
/// desired object path `desired`, the end-effector paths of the initial means (dashed) and the
/// end-effector (light) and object (dark) paths of every run's final mean in `scene`; below, the
/// initial search std per parameter (bars) and how far the dataset's own solution `solution` (the
/// target's library skill mean) lies from the initial mean, per parameter (dots, mean over runs):
/// a dot above its bar lies more than one std away.
///
/// # Errors
/// When a mean has the wrong length or drawing fails.
pub fn qualitative(
    title: &str,
    subtitle: &str,
    scene: &Scene,
    desired: &HostDescriptor,
    solution: &[f64],
    groups: &[QualitativeGroup],
) -> Result<String> {
    // every rollout in one parallel batch
    let mut batch = Vec::new();
    for g in groups {
        for m in distinct(&g.init_means).into_iter().chain(&g.final_means) {
            batch.push(weights(m)?);
        }
    }
    let rollouts = scene.rollout_batch(&batch);
    let mut next = rollouts.into_iter();
    let mut columns = Vec::new();
    let mut all_lines = Vec::new();
    for g in groups {
        let mut lines = Vec::new();
        for _ in distinct(&g.init_means) {
            let ro = next.next().context("missing rollout")?;
            lines.push(Polyline::new(ro.effector, EFFECTOR_INIT).dashed());
        }
        for _ in &g.final_means {
            let ro = next.next().context("missing rollout")?;
            lines.push(Polyline::new(ro.effector, EFFECTOR_LEARNED).opacity(0.8));
            lines.push(Polyline::new(ro.object, OBJECT));
        }
        // the desired path last, over the learned paths that would hide it
        lines.push(Polyline::new(desired.to_vec(), DESIRED).dashed().width(3));
        all_lines.extend(lines.iter().cloned());
        let marks = (0..WEIGHTS)
            .map(|j| {
                let n = g.init_means.len().max(1) as f64;
                g.init_means
                    .iter()
                    .map(|m| (solution.get(j).copied().unwrap_or(f64::NAN) - m[j]).abs())
                    .sum::<f64>()
                    / n
            })
            .collect();
        columns.push((
            Workspace {
                // no grey reach: the view is zoomed on the paths, far inside it
                reach: 0.0,
                title: format!(
                    "{} ({})",
                    g.name,
                    if g.final_means.len() == 1 {
                        "1 run".to_string()
                    } else {
                        format!("{} runs", g.final_means.len())
                    }
                ),
                lines,
                ..Workspace::default()
            },
            Bars {
                title: format!("{}: initial search space", g.name),
                values: g.init_std.clone(),
                marks,
            },
        ));
    }
    // zoomed on the paths (the arm would take most of the panel), metres square
    let pts = all_lines.iter().flat_map(|l| l.points.iter().copied());
    let view = plot::fit_path_view(pts, 0.04, (QUALITATIVE_PX.0, QUALITATIVE_PX.1 * 2 / 3));
    for (ws, _) in &mut columns {
        ws.view = Some(view);
    }
    let line = |label: &str, color: Rgb, dashed: bool| plot::KeyEntry {
        label: label.into(),
        color,
        mark: plot::Mark::Line { dashed, width: 2 },
    };
    let key = vec![
        line("desired object path T*", DESIRED, true),
        line("end effector, initial mean", EFFECTOR_INIT, true),
        line(
            "end effector, learned (one per run)",
            EFFECTOR_LEARNED,
            false,
        ),
        line("object, learned", OBJECT, false),
        plot::KeyEntry {
            label: "initial search std".into(),
            color: [240, 200, 60],
            mark: plot::Mark::Swatch { opacity: 1.0 },
        },
        plot::KeyEntry {
            label: "|dataset's solution - initial mean|".into(),
            color: [255, 0, 0],
            mark: plot::Mark::Dot,
        },
    ];
    plot::columns_svg(&plot::Columns {
        title: title.to_string(),
        subtitle: subtitle.to_string(),
        columns,
        bars_x_label: "parameter (joint 1: 0-5, joint 2: 6-11, joint 3: 12-17)".into(),
        bars_y_label: "rad".into(),
        panel_px: QUALITATIVE_PX,
        key,
    })
}
