//! Columns of a workspace panel above a bar chart, for a paper (the sweep's Figure 5).
//!
//! **May use:** the crate root, [`crate::workspace`], [`crate::bars`], [`crate::key`],
//! `crate::title`, [`crate::ticks`](mod@crate::ticks).

use crate::bars::Bars;
use crate::key::{KeyEntry, draw_key, key_height};
use crate::ticks::{Ticked, tick_label, ticks};
use crate::title::{draw_titles, header_height};
use crate::workspace::{Workspace, draw_workspace_with};
use crate::{AXIS_FONT, PANEL_TITLE_FONT, TICK_FONT, draw_err};
use anyhow::Result;
use plotters::prelude::*;

/// Columns of a workspace panel above a bar chart (the sweep's Figure 5): a title and subtitle
/// above, the workspaces without a legend (their labelled lines go to `key`), bars on one shared
/// y range with a tick per parameter, and the key strip below. `panel_px` is one column's size.
#[derive(Debug, Clone, PartialEq)]
pub struct Columns {
    /// Figure title.
    pub title: String,
    /// Second line.
    pub subtitle: String,
    /// The columns.
    pub columns: Vec<(Workspace, Bars)>,
    /// x axis label of the bar charts.
    pub bars_x_label: String,
    /// y axis label of the bar charts.
    pub bars_y_label: String,
    /// Size of one column (px).
    pub panel_px: (u32, u32),
    /// The key.
    pub key: Vec<KeyEntry>,
}

/// Render [`Columns`] as SVG text.
///
/// # Errors
/// When drawing fails.
pub fn columns_svg(fig: &Columns) -> Result<String> {
    let cols = fig.columns.len().max(1);
    let width = fig.panel_px.0 * cols as u32;
    let header = header_height(&fig.title, &fig.subtitle, width);
    let key_h = key_height(&fig.key, width);
    let top_val = fig
        .columns
        .iter()
        .flat_map(|(_, b)| b.values.iter().chain(&b.marks))
        .copied()
        .filter(|v| v.is_finite())
        .fold(1e-6, f64::max)
        * 1.08;
    let (yticks, ydec) = ticks(0.0, top_val, 5, false);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, header + fig.panel_px.1 + key_h))
            .into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let (top, rest) = root.split_vertically(header);
        draw_titles(&top, &fig.title, &fig.subtitle)?;
        let (grid, key) = rest.split_vertically(fig.panel_px.1);
        let y_fmt = move |v: &f64| tick_label(*v, ydec);
        let x_fmt = |v: &f64| tick_label(*v, 0);
        for ((ws, bars), area) in fig.columns.iter().zip(grid.split_evenly((1, cols)).iter()) {
            let (upper, lower) = area.split_vertically(fig.panel_px.1 * 2 / 3);
            draw_workspace_with(&upper, ws, true)?;
            let n = bars.values.len().max(1);
            let mut c = ChartBuilder::on(&lower)
                .caption(&bars.title, ("sans-serif", PANEL_TITLE_FONT - 2))
                .margin_left(8)
                .margin_right(12)
                .margin_top(4)
                .margin_bottom(4)
                .x_label_area_size(44)
                .y_label_area_size(64)
                .build_cartesian_2d(
                    Ticked::new(
                        -0.5,
                        n as f64 - 0.5,
                        &(0..n).map(|i| i as f64).collect::<Vec<_>>(),
                    ),
                    Ticked::new(0.0, top_val, &yticks),
                )
                .map_err(draw_err)?;
            c.configure_mesh()
                .disable_x_mesh()
                .light_line_style(WHITE.mix(0.0))
                .bold_line_style(RGBColor(230, 230, 230))
                .x_desc(fig.bars_x_label.as_str())
                .y_desc(fig.bars_y_label.as_str())
                .x_label_formatter(&x_fmt)
                .y_label_formatter(&y_fmt)
                .label_style(("sans-serif", TICK_FONT - 1))
                .axis_desc_style(("sans-serif", AXIS_FONT - 1))
                .draw()
                .map_err(draw_err)?;
            c.draw_series(bars.values.iter().enumerate().map(|(i, v)| {
                Rectangle::new(
                    [(i as f64 - 0.35, 0.0), (i as f64 + 0.35, *v)],
                    RGBColor(240, 200, 60).filled(),
                )
            }))
            .map_err(draw_err)?;
            c.draw_series(
                bars.marks
                    .iter()
                    .enumerate()
                    .map(|(i, m)| Circle::new((i as f64, *m), 4, RED.filled())),
            )
            .map_err(draw_err)?;
        }
        draw_key(&key, &fig.key)?;
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::key::Mark;
    use crate::workspace::Polyline;

    #[test]
    fn a_runs_workspace_keeps_its_legend_and_a_papers_has_none() {
        let ws = Workspace {
            title: "w".into(),
            reach: 1.0,
            lines: vec![
                Polyline::new(vec![[0.0, 0.5], [0.1, 0.6]], [200, 0, 0]).labelled("inside"),
            ],
            ..Workspace::default()
        };
        let run = crate::workspace_bars_svg(&[(ws.clone(), Bars::default())], (400, 600)).unwrap();
        assert!(run.contains("inside"));
        let paper = columns_svg(&Columns {
            title: "t".into(),
            subtitle: String::new(),
            columns: vec![(ws, Bars::default())],
            bars_x_label: "parameter".into(),
            bars_y_label: "rad".into(),
            panel_px: (400, 600),
            key: vec![KeyEntry {
                label: "in the key".into(),
                color: [0, 0, 0],
                mark: Mark::Line {
                    dashed: true,
                    width: 2,
                },
            }],
        })
        .unwrap();
        assert!(!paper.contains("inside") && paper.contains("in the key"));
    }
}
