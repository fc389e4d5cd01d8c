//! A figure of line-chart panels on one shared y range, with a title, a subtitle and a key strip
//! below (the sweep's Figures 2-4).
//!
//! **May use:** the crate root, [`crate::chart`], `crate::frame`, [`crate::key`], `crate::title`,
//! [`crate::ticks`](mod@crate::ticks).

use crate::chart::{Series, bounds};
use crate::frame::{Frame, insert_overlay};
use crate::key::{KeyEntry, draw_key, key_height};
use crate::ticks::{Ticked, tick_label, ticks};
use crate::title::{draw_titles, header_height};
use crate::{AXIS_FONT, PANEL_TITLE_FONT, TICK_FONT, draw_err};
use anyhow::Result;
use plotters::prelude::*;

/// One panel of a [`PanelChart`]: a title and its series (their labels go to the key, not here).
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Panel title.
    pub title: String,
    /// Series; `x` values are drawn at integer ticks when [`PanelChart::integer_x`].
    pub series: Vec<Series>,
}

/// A figure of line-chart panels sharing one y range.
#[derive(Debug, Clone, PartialEq)]
pub struct PanelChart {
    /// Figure title (first line).
    pub title: String,
    /// Second line: what is averaged, over how many runs.
    pub subtitle: String,
    /// x axis label.
    pub x_label: String,
    /// y axis label.
    pub y_label: String,
    /// The panels, row by row.
    pub panels: Vec<Panel>,
    /// Panels per row.
    pub columns: usize,
    /// Size of one panel (px).
    pub panel_px: (u32, u32),
    /// Opacity of the ±std bands.
    pub band_opacity: f64,
    /// Ticks of the x axis at integers only (iterations).
    pub integer_x: bool,
    /// The x range shown (`None`: every value); points outside it are cut at the edge.
    pub x_range: Option<(f64, f64)>,
    /// The y range shown (`None`: every value and band); points outside it are cut at the edge.
    pub y_range: Option<(f64, f64)>,
    /// The key, below the panels.
    pub key: Vec<KeyEntry>,
}

/// The panels' shared ranges: every value and band, padded by 4 % in y; `(0, 1, 0, 1)` without a
/// point.
fn series_range(series: &[&Series]) -> Result<(f64, f64, f64, f64)> {
    let Some((lo, hi, xlo, mut xhi)) = bounds(series)? else {
        return Ok((0.0, 1.0, 0.0, 1.0));
    };
    if xhi <= xlo {
        xhi = xlo + 1.0;
    }
    let pad = ((hi - lo) * 0.04).max(1e-9);
    Ok((lo - pad, hi + pad, xlo, xhi))
}

/// Render a [`PanelChart`] as SVG text.
///
/// # Errors
/// When a series has mismatched lengths or non-finite values, or drawing fails.
pub fn panel_chart_svg(chart: &PanelChart) -> Result<String> {
    let cols = chart.columns.max(1);
    let rows = chart.panels.len().div_ceil(cols).max(1);
    let width = chart.panel_px.0 * cols as u32;
    let all: Vec<&Series> = chart.panels.iter().flat_map(|p| &p.series).collect();
    let (lo, hi, xlo, xhi) = series_range(&all)?;
    let (lo, hi) = chart.y_range.unwrap_or((lo, hi));
    let (xlo, xhi) = chart.x_range.unwrap_or((xlo, xhi));
    let (yticks, ydec) = ticks(lo, hi, 10, false);
    let (xticks, xdec) = ticks(xlo, xhi, 8, chart.integer_x);
    let header = header_height(&chart.title, &chart.subtitle, width);
    let key_h = key_height(&chart.key, width);
    let height = header + chart.panel_px.1 * rows as u32 + key_h;
    let mut svg = String::new();
    let mut overlay = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let (top, rest) = root.split_vertically(header);
        draw_titles(&top, &chart.title, &chart.subtitle)?;
        let (grid, key) = rest.split_vertically(chart.panel_px.1 * rows as u32);
        let y_fmt = move |v: &f64| tick_label(*v, ydec);
        let x_fmt = move |v: &f64| tick_label(*v, xdec);
        for (i, (panel, area)) in chart
            .panels
            .iter()
            .zip(grid.split_evenly((rows, cols)).iter())
            .enumerate()
        {
            let mut c = ChartBuilder::on(area)
                .caption(&panel.title, ("sans-serif", PANEL_TITLE_FONT))
                .margin_left(8)
                .margin_right(16)
                .margin_top(4)
                .margin_bottom(4)
                .x_label_area_size(48)
                .y_label_area_size(76)
                .build_cartesian_2d(Ticked::new(xlo, xhi, &xticks), Ticked::new(lo, hi, &yticks))
                .map_err(draw_err)?;
            c.configure_mesh()
                .light_line_style(WHITE.mix(0.0))
                .bold_line_style(RGBColor(225, 225, 225))
                .x_desc(chart.x_label.as_str())
                .y_desc(chart.y_label.as_str())
                .x_label_formatter(&x_fmt)
                .y_label_formatter(&y_fmt)
                .label_style(("sans-serif", TICK_FONT))
                .axis_desc_style(("sans-serif", AXIS_FONT))
                .draw()
                .map_err(draw_err)?;
            // bands, then the lines over every band, at full precision and cut at the edges
            let frame = Frame::of(c.plotting_area(), (xlo, xhi), (lo, hi));
            let refs: Vec<&Series> = panel.series.iter().collect();
            overlay += &frame.draw(i, &refs, chart.band_opacity);
        }
        draw_key(&key, &chart.key)?;
        root.present().map_err(draw_err)?;
    }
    insert_overlay(&mut svg, &overlay);
    Ok(svg)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::key::KeyEntry;

    #[test]
    fn a_panel_chart_has_its_key_below_the_panels() {
        let s = |label: &str, dashed| Series {
            label: label.into(),
            color: [10, 20, 30],
            x: vec![0.0, 1.0, 2.0],
            mean: vec![-1.0, -0.5, -0.4],
            std: Some(vec![0.1, 0.1, 0.1]),
            dashed,
        };
        let chart = PanelChart {
            title: "T".into(),
            subtitle: "S".into(),
            x_label: "iteration".into(),
            y_label: "reward".into(),
            panels: vec![
                Panel {
                    title: "k = 1".into(),
                    series: vec![s("partial", false), s("full", true)],
                },
                Panel {
                    title: "k = 2".into(),
                    series: vec![s("partial", false)],
                },
            ],
            columns: 2,
            panel_px: (300, 250),
            band_opacity: 0.12,
            integer_x: true,
            x_range: None,
            y_range: None,
            key: vec![
                KeyEntry::of(&s("partial", false)),
                KeyEntry::of(&s("full", true)),
            ],
        };
        let svg = panel_chart_svg(&chart).unwrap();
        assert!(svg.starts_with("<svg"));
        // the key's text lies below every panel (y > header + panel height)
        let y_of = |text: &str| -> f64 {
            let at = svg.find(&format!(">\n{text}\n</text>")).unwrap();
            let tag = &svg[svg[..at].rfind("<text").unwrap()..at];
            let y = tag.split("y=\"").nth(1).unwrap();
            y[..y.find('"').unwrap()].parse().unwrap()
        };
        assert!(y_of("full") > 250.0, "the key is not below the panels");
        // integer ticks only
        assert!(!svg.contains(">\n0.5\n<") && svg.contains(">\n1\n<"));
        let mut bad = chart.clone();
        bad.panels[0].series[0].mean[1] = f64::NAN;
        assert!(panel_chart_svg(&bad).is_err());
    }
}
