//! Figures of learning runs and sweeps (SVG, written atomically).
//!
//! - `curve.svg` of a run: reward of the mean, mean and best sample reward per iteration.
//! - `workspace.svg` of a run: the paper's Figure 5 for one run — top, the workspace with the desired
//!   object path `T*`, the object path achieved by the final mean, and the end-effector paths of the
//!   initial and the final mean; bottom, the initial search space's standard deviation per parameter
//!   (bars) and how far learning moved each parameter (dots).
//! - sweep figures: mean reward per iteration with a ±1 std band per setting (the paper's Figures 2,
//!   3 and 4), and Figure 5's qualitative picture.

use crate::experiment::{Init, RunResult, Setup};
use crate::learn::IterationRecord;
use crate::rollout::Scene;
use crate::scene;
use crate::sweep::{CellResult, Plan, SummaryRow};
use crate::{WEIGHTS, dataset};
use anyhow::{Context, Result, anyhow};
use plotters::prelude::*;
use std::path::Path;

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

fn err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("drawing failed: {e:?}")
}

/// Render into an SVG string with `draw`, then write it atomically to `path`.
fn svg(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<SVGBackend<'_>, plotters::coord::Shift>) -> Result<()>,
) -> Result<()> {
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        draw(&root)?;
        root.present().map_err(err)?;
    }
    crate::atomic::write(path, buf.as_bytes())
        .with_context(|| format!("writing figure {}", path.display()))
}

/// A named curve with an optional ±std band.
pub struct Curve<'a> {
    /// Legend label.
    pub label: &'a str,
    /// `(mean, std)` per iteration.
    pub points: Vec<(f64, f64)>,
}

fn bounds(curves: &[Curve<'_>]) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for c in curves {
        for &(m, s) in &c.points {
            if m.is_finite() {
                let s = if s.is_finite() { s } else { 0.0 };
                lo = lo.min(m - s);
                hi = hi.max(m + s);
            }
        }
    }
    if !lo.is_finite() || !hi.is_finite() {
        return (-1.0, 0.0);
    }
    let pad = 0.05 * (hi - lo).max(1e-9);
    (lo - pad, hi + pad)
}

/// Draw reward curves with bands on `area`.
fn draw_curves(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    title: &str,
    curves: &[Curve<'_>],
) -> Result<()> {
    let n = curves
        .iter()
        .map(|c| c.points.len())
        .max()
        .unwrap_or(1)
        .max(2);
    let (lo, hi) = bounds(curves);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .build_cartesian_2d(0f64..(n - 1) as f64, lo..hi)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("iteration")
        .y_desc("reward (-cost)")
        .draw()
        .map_err(err)?;
    for (i, c) in curves.iter().enumerate() {
        let col = PALETTE[i % PALETTE.len()];
        if c.points.iter().any(|p| p.1 > 0.0) {
            let mut band: Vec<(f64, f64)> = c
                .points
                .iter()
                .enumerate()
                .map(|(x, p)| (x as f64, p.0 + p.1))
                .collect();
            band.extend(
                c.points
                    .iter()
                    .enumerate()
                    .rev()
                    .map(|(x, p)| (x as f64, p.0 - p.1)),
            );
            chart
                .draw_series(std::iter::once(Polygon::new(band, col.mix(0.15))))
                .map_err(err)?;
        }
        chart
            .draw_series(LineSeries::new(
                c.points.iter().enumerate().map(|(x, p)| (x as f64, p.0)),
                col.stroke_width(2),
            ))
            .map_err(err)?
            .label(c.label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], col.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(err)?;
    Ok(())
}

/// A labelled 2-D path for the workspace picture.
pub struct Path2<'a> {
    /// Legend label.
    pub label: &'a str,
    /// Points (m).
    pub points: &'a [[f64; 2]],
    /// Colour.
    pub color: RGBColor,
    /// Dashed.
    pub dashed: bool,
}

/// The plotted region: the bounding box of the arm and the paths, padded by 0.15 m and widened to the
/// area's aspect ratio so that metres are square.
fn view(
    pixels: (u32, u32),
    arm: Option<[f64; 3]>,
    paths: &[Path2<'_>],
) -> ((f64, f64), (f64, f64)) {
    let mut pts: Vec<[f64; 2]> = paths
        .iter()
        .flat_map(|p| p.points.iter().copied())
        .collect();
    if let Some(q) = arm {
        pts.extend(scene::forward(&q));
    }
    pts.push([0.0, 0.0]);
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for p in pts.iter().filter(|p| p[0].is_finite() && p[1].is_finite()) {
        x0 = x0.min(p[0]);
        x1 = x1.max(p[0]);
        y0 = y0.min(p[1]);
        y1 = y1.max(p[1]);
    }
    let pad = 0.15;
    let (mut w, mut h) = (x1 - x0 + 2.0 * pad, y1 - y0 + 2.0 * pad);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    // plotting area minus the label areas, roughly
    let aspect = f64::from(pixels.0.saturating_sub(80).max(1))
        / f64::from(pixels.1.saturating_sub(80).max(1));
    if w / h < aspect {
        w = h * aspect;
    } else {
        h = w / aspect;
    }
    ((cx - w / 2.0, cx + w / 2.0), (cy - h / 2.0, cy + h / 2.0))
}

/// The workspace (reach half-disc), an arm pose and labelled paths.
fn draw_workspace(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    title: &str,
    arm: Option<[f64; 3]>,
    paths: &[Path2<'_>],
) -> Result<()> {
    let r = scene::REACH;
    let ((x0, x1), (y0, y1)) = view(area.dim_in_pixel(), arm, paths);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(30)
        .y_label_area_size(45)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .draw()
        .map_err(err)?;
    let disc: Vec<(f64, f64)> = (0..=90)
        .map(|i| {
            let a = std::f64::consts::PI * f64::from(i) / 90.0;
            (r * a.cos(), r * a.sin())
        })
        .collect();
    chart
        .draw_series(std::iter::once(Polygon::new(
            disc,
            RGBColor(200, 200, 200).mix(0.35),
        )))
        .map_err(err)?;
    if let Some(q) = arm {
        let pts = scene::forward(&q);
        chart
            .draw_series(LineSeries::new(
                pts.iter().map(|p| (p[0], p[1])),
                RGBColor(60, 60, 60).stroke_width(5),
            ))
            .map_err(err)?;
    }
    for p in paths {
        let pts: Vec<(f64, f64)> = p.points.iter().map(|q| (q[0], q[1])).collect();
        let style = p.color.stroke_width(2);
        let color = p.color;
        if p.dashed {
            chart
                .draw_series(DashedLineSeries::new(pts, 6, 4, style))
                .map_err(err)?
        } else {
            chart
                .draw_series(LineSeries::new(pts, style))
                .map_err(err)?
        }
        .label(p.label)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(err)?;
    Ok(())
}

/// Bars of the initial search std per parameter and dots of how far learning moved it.
fn draw_std_bars(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    std: &[f64],
    moved: &[f64],
) -> Result<()> {
    let top = std.iter().chain(moved).copied().fold(1e-6, f64::max) * 1.1;
    let mut chart = ChartBuilder::on(area)
        .caption(
            "initial search std per parameter (bars), |final mean - initial mean| (dots)",
            ("sans-serif", 14),
        )
        .margin(12)
        .x_label_area_size(30)
        .y_label_area_size(45)
        .build_cartesian_2d(-0.5f64..(std.len() as f64 - 0.5), 0f64..top)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("parameter w[j*6+b]")
        .y_desc("rad")
        .draw()
        .map_err(err)?;
    chart
        .draw_series(std.iter().enumerate().map(|(i, s)| {
            Rectangle::new(
                [(i as f64 - 0.35, 0.0), (i as f64 + 0.35, *s)],
                RGBColor(240, 200, 60).filled(),
            )
        }))
        .map_err(err)?;
    chart
        .draw_series(
            moved
                .iter()
                .enumerate()
                .map(|(i, m)| Circle::new((i as f64, *m), 4, RED.filled())),
        )
        .map_err(err)?;
    Ok(())
}

/// `curve.svg` and `workspace.svg` of one run.
///
/// # Errors
/// When a figure cannot be drawn or written.
pub fn run_figures(dir: &Path, setup: &Setup, result: &RunResult) -> Result<()> {
    let recs = &result.state.records;
    let curves = [
        Curve {
            label: "reward of the mean",
            points: recs.iter().map(|r| (r.reward_of_mean, 0.0)).collect(),
        },
        Curve {
            label: "mean sample reward",
            points: recs.iter().map(|r| (r.mean_reward, 0.0)).collect(),
        },
        Curve {
            label: "best sample",
            points: recs.iter().map(|r| (r.best_sample, 0.0)).collect(),
        },
    ];
    let title = format!(
        "{}-{} {} (sources {:?})",
        setup.dataset, setup.target, setup.init, result.selected
    );
    svg(&dir.join("curve.svg"), (800, 500), |root| {
        draw_curves(root, &title, &curves)
    })?;

    let scene = Scene::new(setup.dataset);
    let init = scene.rollout(&result.state.init_mean()?);
    let fin = scene.rollout(&result.state.mean()?);
    let skills = dataset::library_ref(setup.dataset)?;
    let target = &skills[setup.target - 1].descriptor;
    let init_cov = result.state.init_cov()?;
    let std: Vec<f64> = (0..WEIGHTS).map(|i| init_cov[(i, i)].sqrt()).collect();
    let moved: Vec<f64> = (0..WEIGHTS)
        .map(|i| (result.state.mean[i] - result.state.init_mean[i]).abs())
        .collect();
    let arm = init.ticks.first().map(|t| t.joints);
    svg(&dir.join("workspace.svg"), (800, 900), |root| {
        let (top, bottom) = root.split_vertically(600);
        draw_workspace(
            &top,
            &title,
            arm,
            &[
                Path2 {
                    label: "desired object path T*",
                    points: target,
                    color: RED,
                    dashed: true,
                },
                Path2 {
                    label: "object, final mean",
                    points: &fin.object,
                    color: RGBColor(120, 0, 0),
                    dashed: false,
                },
                Path2 {
                    label: "end effector, initial mean",
                    points: &init.effector,
                    color: RGBColor(120, 170, 230),
                    dashed: true,
                },
                Path2 {
                    label: "end effector, final mean",
                    points: &fin.effector,
                    color: RGBColor(31, 119, 180),
                    dashed: false,
                },
            ],
        )?;
        draw_std_bars(&bottom, &std, &moved)
    })
}

/// The demo's combined learning curve.
///
/// # Errors
/// When the figure cannot be written.
pub fn demo_figure(out: &Path, runs: &[(Init, Vec<IterationRecord>)]) -> Result<()> {
    let names: Vec<String> = runs.iter().map(|(i, _)| i.to_string()).collect();
    let curves: Vec<Curve<'_>> = runs
        .iter()
        .zip(&names)
        .map(|((_, recs), n)| Curve {
            label: n,
            points: recs.iter().map(|r| (r.reward_of_mean, 0.0)).collect(),
        })
        .collect();
    svg(&out.join("curves.svg"), (800, 500), |root| {
        draw_curves(root, "demo: reward of the mean", &curves)
    })
}

/// The sweep's figures: per dataset, the large-library curves (Figure 2), the small-library curves
/// (Figure 3, paper preset), all settings by initialisation and k (Figure 4), and Figure 5.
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
        let pick = |prefix: &str| -> Vec<Curve<'_>> {
            rows.iter()
                .filter(|r| r.dataset == *ds && r.label.starts_with(prefix))
                .map(|r| Curve {
                    label: &r.label,
                    points: r.curve.clone(),
                })
                .collect()
        };
        let large = pick("large");
        svg(
            &dir.join(format!("fig2-large-library-{ds}.svg")),
            (900, 560),
            |root| {
                draw_curves(
                    root,
                    &format!("dataset {ds}: large library (N = 9)"),
                    &large,
                )
            },
        )?;
        let small = pick("small");
        if !small.is_empty() {
            svg(
                &dir.join(format!("fig3-small-library-{ds}.svg")),
                (900, 560),
                |root| {
                    draw_curves(
                        root,
                        &format!("dataset {ds}: small libraries (N = k)"),
                        &small,
                    )
                },
            )?;
        }
        figure5(dir, ds, results)?;
    }
    Ok(())
}

/// Figure 5: for the first target of the sweep, the end-effector and object paths of every repeat's
/// final mean, per initialisation (k = 2 for the transfers, large library).
fn figure5(dir: &Path, ds: &str, results: &[CellResult<'_>]) -> Result<()> {
    let dataset: dataset::Dataset = ds.parse()?;
    let scene = Scene::new(dataset);
    let Some(first) = results.iter().find(|r| r.cell.setup.dataset == dataset) else {
        return Ok(());
    };
    let target = first.cell.setup.target;
    let skills = dataset::library_ref(dataset)?;
    let groups = [
        ("large baseline", "baseline"),
        ("large k=2 partial", "partial k=2"),
        ("large k=2 full", "full k=2"),
    ];
    let mut panels = Vec::new();
    for (label, name) in groups {
        let mut eff = Vec::new();
        let mut obj = Vec::new();
        let mut std = vec![0.0; WEIGHTS];
        for r in results.iter().filter(|r| {
            r.cell.setup.dataset == dataset
                && r.cell.setup.target == target
                && r.cell.labels.iter().any(|l| l == label)
        }) {
            let ro = scene.rollout(&r.state.mean()?);
            eff.push(ro.effector);
            obj.push(ro.object);
            let c = r.state.init_cov()?;
            std = (0..WEIGHTS).map(|i| c[(i, i)].sqrt()).collect();
        }
        panels.push((name, eff, obj, std));
    }
    let desired = &skills[target - 1].descriptor;
    svg(
        &dir.join(format!("fig5-qualitative-{ds}.svg")),
        (1500, 800),
        |root| {
            let cols = root.split_evenly((2, 3));
            for (i, (name, eff, obj, std)) in panels.iter().enumerate() {
                let mut paths = vec![Path2 {
                    label: "desired T*",
                    points: desired,
                    color: RED,
                    dashed: true,
                }];
                for (e, o) in eff.iter().zip(obj) {
                    paths.push(Path2 {
                        label: "end effector",
                        points: e,
                        color: RGBColor(120, 170, 230),
                        dashed: false,
                    });
                    paths.push(Path2 {
                        label: "object",
                        points: o,
                        color: RGBColor(60, 60, 60),
                        dashed: false,
                    });
                }
                draw_workspace(&cols[i], &format!("{ds}-{target} {name}"), None, &paths)?;
                draw_std_bars(&cols[i + 3], std, &[])?;
            }
            Ok(())
        },
    )
}
