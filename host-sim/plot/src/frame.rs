//! Curves at full precision over a chart: a chart's plotting area mapped to SVG coordinates without
//! plotters' rounding, and the SVG of bands and lines inserted over the rendered document.
//!
//! **May use:** the crate root and [`crate::chart`] (the series).

use crate::Rgb;
use crate::chart::Series;
use plotters::prelude::*;

/// A chart's plotting area in SVG pixels and the data ranges it shows: it maps data to SVG
/// coordinates without rounding (plotters rounds every coordinate to a whole pixel, which draws a
/// smooth curve as a staircase), with plotters' own convention (`x` from the left pixel to the
/// right one, `y` from the bottom pixel up to the top one).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Frame {
    /// Left and right pixel.
    px: (f64, f64),
    /// Bottom and top pixel.
    py: (f64, f64),
    /// The x range shown.
    x: (f64, f64),
    /// The y range shown.
    y: (f64, f64),
}

impl Frame {
    pub(crate) fn of<DB: DrawingBackend, CT: plotters::coord::CoordTranslate>(
        area: &DrawingArea<DB, CT>,
        x: (f64, f64),
        y: (f64, f64),
    ) -> Self {
        let (xr, yr) = area.get_pixel_range();
        Self {
            px: (f64::from(xr.start), f64::from(xr.end - 1)),
            py: (f64::from(yr.end - 1), f64::from(yr.start)),
            x,
            y,
        }
    }

    fn map(&self, x: f64, y: f64) -> (f64, f64) {
        (
            self.px.0 + (x - self.x.0) / (self.x.1 - self.x.0) * (self.px.1 - self.px.0),
            self.py.0 + (y - self.y.0) / (self.y.1 - self.y.0) * (self.py.1 - self.py.0),
        )
    }

    /// The points of `s` (mean, or mean + `sign` band) inside the x range, with one neighbour on
    /// each side so that the line reaches the edges, as SVG coordinates.
    fn points(&self, s: &Series, sign: f64) -> Vec<(f64, f64)> {
        let n = s.x.len();
        let inside: Vec<usize> = (0..n)
            .filter(|&i| s.x[i] >= self.x.0 && s.x[i] <= self.x.1)
            .collect();
        let (Some(&first), Some(&last)) = (inside.first(), inside.last()) else {
            return Vec::new();
        };
        (first.saturating_sub(1)..=(last + 1).min(n - 1))
            .map(|i| {
                let d = s.std.as_ref().map_or(0.0, |d| d[i]);
                self.map(s.x[i], s.mean[i] + sign * d)
            })
            .collect()
    }

    /// SVG for `series` in this frame, cut at its edges (clip path `reprise-plot-{id}`): every
    /// band (opacity `band_opacity`), then every line over them.
    pub(crate) fn draw(&self, id: usize, series: &[&Series], band_opacity: f64) -> String {
        let coords = |pts: &[(f64, f64)]| -> String {
            pts.iter()
                .map(|(x, y)| format!("{x:.2},{y:.2}"))
                .collect::<Vec<_>>()
                .join(" ")
        };
        let hex = |c: Rgb| format!("#{:02X}{:02X}{:02X}", c[0], c[1], c[2]);
        let (x0, x1) = (self.px.0.min(self.px.1), self.px.0.max(self.px.1));
        let (y0, y1) = (self.py.0.min(self.py.1), self.py.0.max(self.py.1));
        let mut out = format!(
            "<defs><clipPath id=\"reprise-plot-{id}\"><rect x=\"{x0}\" y=\"{y0}\" width=\"{}\" \
             height=\"{}\"/></clipPath></defs>\n<g clip-path=\"url(#reprise-plot-{id})\">\n",
            x1 - x0,
            y1 - y0
        );
        for s in series.iter().filter(|s| s.std.is_some()) {
            let mut band = self.points(s, 1.0);
            band.extend(self.points(s, -1.0).into_iter().rev());
            out += &format!(
                "<polygon points=\"{}\" fill=\"{}\" fill-opacity=\"{band_opacity}\" stroke=\"none\"/>\n",
                coords(&band),
                hex(s.color)
            );
        }
        for s in series {
            let dash = if s.dashed {
                " stroke-dasharray=\"6 4\""
            } else {
                ""
            };
            out += &format!(
                "<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"2\" \
                 stroke-linejoin=\"round\"{dash}/>\n",
                coords(&self.points(s, 0.0)),
                hex(s.color)
            );
        }
        out + "</g>\n"
    }
}

/// Put `overlay` (SVG elements) at the end of the document `svg`, over everything drawn before.
pub(crate) fn insert_overlay(svg: &mut String, overlay: &str) {
    if let Some(at) = svg.rfind("</svg>") {
        svg.insert_str(at, overlay);
    }
}
