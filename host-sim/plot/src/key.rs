//! The key of a paper figure: its entries (a line, a swatch or a dot, and a label) laid out in
//! centred rows in a strip of its own below the panels.
//!
//! **May use:** the crate root and [`crate::chart`] (a series' entry).

use crate::chart::Series;
use crate::{Area, KEY_FONT, Rgb, color, draw_err, text_width};
use anyhow::Result;
use plotters::prelude::*;

/// How an entry of a figure's key is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mark {
    /// A line segment, solid or dashed (the series' own dash pattern), of a width in pixels.
    Line {
        /// Dashed.
        dashed: bool,
        /// Width (px).
        width: u32,
    },
    /// A filled square (a band or a bar), with an opacity.
    Swatch {
        /// Opacity in `[0, 1]`.
        opacity: f64,
    },
    /// A filled dot.
    Dot,
}

/// An entry of a figure's key, drawn in the key strip below the panels.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyEntry {
    /// Text.
    pub label: String,
    /// Colour.
    pub color: Rgb,
    /// How it is drawn.
    pub mark: Mark,
}

impl KeyEntry {
    /// The key entry of a series: its line (dashed if it is).
    pub fn of(series: &Series) -> Self {
        Self {
            label: series.label.clone(),
            color: series.color,
            mark: Mark::Line {
                dashed: series.dashed,
                width: 2,
            },
        }
    }
}

/// Width of a key entry's mark and the gap to its text (px).
const KEY_MARK: i32 = 30;
const KEY_ROW: i32 = 22;

/// The rows of key entries that fit in `width` px, as indices.
pub(crate) fn key_rows(key: &[KeyEntry], width: i32) -> Vec<Vec<usize>> {
    let mut rows: Vec<Vec<usize>> = Vec::new();
    let mut used = width;
    for (i, e) in key.iter().enumerate() {
        let w = KEY_MARK + text_width(&e.label, KEY_FONT) + 24;
        if used + w > width && rows.last().is_none_or(|r| !r.is_empty()) {
            rows.push(Vec::new());
            used = 0;
        }
        if let Some(r) = rows.last_mut() {
            r.push(i);
        }
        used += w;
    }
    rows
}

/// Height (px) of the key strip for `key` in a figure `width` px wide.
pub(crate) fn key_height(key: &[KeyEntry], width: u32) -> u32 {
    let rows = key_rows(key, width as i32 - 40).len() as u32;
    if rows == 0 {
        0
    } else {
        rows * KEY_ROW as u32 + 16
    }
}

/// Draw the key, each row centred, in `area` (the strip below the panels).
pub(crate) fn draw_key(area: &Area<'_>, key: &[KeyEntry]) -> Result<()> {
    let (w, _) = area.dim_in_pixel();
    let style = ("sans-serif", KEY_FONT).into_font().color(&BLACK).pos(
        plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Left,
            plotters::style::text_anchor::VPos::Center,
        ),
    );
    for (row, idx) in key_rows(key, w as i32 - 40).iter().enumerate() {
        let widths: Vec<i32> = idx
            .iter()
            .map(|&i| KEY_MARK + text_width(&key[i].label, KEY_FONT) + 24)
            .collect();
        let mut x = (w as i32 - widths.iter().sum::<i32>()) / 2;
        let y = 8 + KEY_ROW / 2 + row as i32 * KEY_ROW;
        for (&i, &wi) in idx.iter().zip(&widths) {
            let e = &key[i];
            let col = color(e.color);
            match e.mark {
                Mark::Line { dashed, width } => {
                    let style = col.stroke_width(width);
                    let segments: &[(i32, i32)] = if dashed {
                        &[(0, 6), (10, 16), (20, 24)]
                    } else {
                        &[(0, 24)]
                    };
                    for (a, b) in segments {
                        area.draw(&PathElement::new(vec![(x + a, y), (x + b, y)], style))
                            .map_err(draw_err)?;
                    }
                }
                Mark::Swatch { opacity } => {
                    area.draw(&Rectangle::new(
                        [(x + 4, y - 6), (x + 20, y + 6)],
                        col.mix(opacity).filled(),
                    ))
                    .map_err(draw_err)?;
                }
                Mark::Dot => {
                    area.draw(&Circle::new((x + 12, y), 4, col.filled()))
                        .map_err(draw_err)?;
                }
            }
            area.draw_text(&e.label, &style, (x + KEY_MARK, y))
                .map_err(draw_err)?;
            x += wi;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn the_key_wraps_and_keeps_every_entry() {
        let e = |l: &str| KeyEntry {
            label: l.into(),
            color: [0, 0, 0],
            mark: Mark::Dot,
        };
        let key: Vec<KeyEntry> = (0..9).map(|i| e(&format!("setting number {i}"))).collect();
        let rows = key_rows(&key, 600);
        assert!(rows.len() > 1);
        assert_eq!(rows.iter().flatten().count(), 9);
        assert_eq!(key_height(&[], 600), 0);
    }
}
