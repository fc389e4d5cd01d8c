//! A line chart of a run: series of `mean ± band` over `x`, the legend inside the plot; and the
//! checks and ranges of series that every chart shares.
//!
//! **May use:** the crate root and `crate::frame` (unrounded curves).

use crate::frame::{Frame, insert_overlay};
use crate::{Rgb, color, draw_err};
use anyhow::Result;
use plotters::prelude::*;

/// A series of a line chart: `mean[i]` at `x[i]`, with an optional ±`std[i]` band; an empty
/// `label` draws the series without a legend entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Colour.
    pub color: Rgb,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Values.
    pub mean: Vec<f64>,
    /// Optional half-widths of a band around the mean (same length), drawn translucent: a
    /// standard deviation or a confidence interval's half-width, as the caller says in its key.
    pub std: Option<Vec<f64>>,
    /// Dashed line.
    pub dashed: bool,
}

/// A line chart of several series with optional ±std bands, as SVG; the axes span every value.
///
/// # Errors
/// When a series has mismatched lengths or non-finite values, or drawing fails.
pub fn line_chart_svg(
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    size: (u32, u32),
) -> Result<String> {
    line_chart_svg_in(title, x_label, y_label, series, size, None)
}

/// [`line_chart_svg`] on the y range `y_range` when given: the series are drawn at full precision
/// and cut at the plotting area's edges, so a few far values (an early spike) do not squash the
/// rest; [`focus_range`] gives such a range.
///
/// # Errors
/// As [`line_chart_svg`].
pub fn line_chart_svg_in(
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    size: (u32, u32),
    y_range: Option<(f64, f64)>,
) -> Result<String> {
    let refs: Vec<&Series> = series.iter().collect();
    let (lo, hi, xlo, xhi) = bounds(&refs)?.unwrap_or((0.0, 1.0, 0.0, 1.0));
    let pad = ((hi - lo) * 0.05).max(1e-9);
    let xpad = if xhi > xlo { 0.0 } else { 1.0 };
    let (ylo, yhi) = y_range.unwrap_or((lo - pad, hi + pad));
    let mut svg = String::new();
    let mut overlay = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(xlo..(xhi + xpad), ylo..yhi)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .draw()
            .map_err(draw_err)?;
        if y_range.is_some() {
            let frame = Frame::of(chart.plotting_area(), (xlo, xhi + xpad), (ylo, yhi));
            overlay = frame.draw(0, &refs, 0.2);
            // the legend from empty series of the same style
            for s in series.iter().filter(|s| !s.label.is_empty()) {
                let col = color(s.color);
                chart
                    .draw_series(LineSeries::new(std::iter::empty::<(f64, f64)>(), col))
                    .map_err(draw_err)?
                    .label(s.label.clone())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 16, y)], col.stroke_width(2))
                    });
            }
        }
        if y_range.is_none() {
            for s in series {
                draw_plain(&mut chart, s)?;
            }
        }
        if series.iter().any(|s| !s.label.is_empty()) {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()
                .map_err(draw_err)?;
        }
        root.present().map_err(draw_err)?;
    }
    insert_overlay(&mut svg, &overlay);
    Ok(svg)
}

/// One series drawn by plotters (its coordinates rounded to whole pixels): the band, then the
/// line, with a legend entry when it has a label.
fn draw_plain<'a, X, Y>(
    chart: &mut ChartContext<'a, SVGBackend<'a>, Cartesian2d<X, Y>>,
    s: &Series,
) -> Result<()>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let col = color(s.color);
    if let Some(std) = &s.std {
        let mut band: Vec<(f64, f64)> =
            s.x.iter()
                .zip(&s.mean)
                .zip(std)
                .map(|((&x, &m), &d)| (x, m + d))
                .collect();
        band.extend(
            s.x.iter()
                .zip(&s.mean)
                .zip(std)
                .rev()
                .map(|((&x, &m), &d)| (x, m - d)),
        );
        chart
            .draw_series(std::iter::once(Polygon::new(band, col.mix(0.2).filled())))
            .map_err(draw_err)?;
    }
    let pts: Vec<(f64, f64)> = s.x.iter().copied().zip(s.mean.iter().copied()).collect();
    let style = col.stroke_width(2);
    let legend =
        move |(x, y): (i32, i32)| PathElement::new(vec![(x, y), (x + 16, y)], col.stroke_width(2));
    // a series with an empty label gets no legend entry
    let drawn = if s.dashed {
        chart
            .draw_series(DashedLineSeries::new(pts, 6, 4, style))
            .map_err(draw_err)?
    } else {
        chart
            .draw_series(LineSeries::new(pts, style))
            .map_err(draw_err)?
    };
    if !s.label.is_empty() {
        drawn.label(s.label.clone()).legend(legend);
    }

    Ok(())
}

/// The lowest and highest `mean ∓ band` and `x` of `series`, `None` when they hold no point.
///
/// # Errors
/// When a series' `x`, `mean` and `std` differ in length or hold a non-finite value.
pub(crate) fn bounds(series: &[&Series]) -> Result<Option<(f64, f64, f64, f64)>> {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    let mut xlo = f64::INFINITY;
    let mut xhi = f64::NEG_INFINITY;
    for s in series {
        if s.x.len() != s.mean.len() || s.std.as_ref().is_some_and(|d| d.len() != s.mean.len()) {
            anyhow::bail!("series {:?}: x, mean and std lengths differ", s.label);
        }
        for (i, (&x, &m)) in s.x.iter().zip(&s.mean).enumerate() {
            let d = s.std.as_ref().map_or(0.0, |d| d[i]);
            if !(x.is_finite() && m.is_finite() && d.is_finite()) {
                anyhow::bail!("series {:?}: non-finite value at index {i}", s.label);
            }
            lo = lo.min(m - d);
            hi = hi.max(m + d);
            xlo = xlo.min(x);
            xhi = xhi.max(x);
        }
    }
    Ok(lo.is_finite().then_some((lo, hi, xlo, xhi)))
}

/// A y range that shows `series` from `from_x` on: the lowest and highest `mean ∓ band` of the
/// points with `from_x <= x <= to_x`, padded by 4 % of the span. Points before `from_x` (the start
/// of a learning curve, an early spike) may fall outside it and are cut at the edge.
pub fn focus_range(series: &[&Series], from_x: f64, to_x: f64) -> Option<(f64, f64)> {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for s in series {
        for (i, (&x, &m)) in s.x.iter().zip(&s.mean).enumerate() {
            let d = s.std.as_ref().map_or(0.0, |d| d[i]);
            if (from_x..=to_x).contains(&x) && m.is_finite() && d.is_finite() {
                lo = lo.min(m - d);
                hi = hi.max(m + d);
            }
        }
    }
    (lo.is_finite() && hi >= lo).then(|| {
        let pad = ((hi - lo) * 0.04).max(1e-9);
        (lo - pad, hi + pad)
    })
}
