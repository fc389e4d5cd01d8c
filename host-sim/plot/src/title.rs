//! A paper figure's title and subtitle: broken at spaces into lines that fit, centred at the top.
//!
//! **May use:** the crate root.

use crate::{Area, SUBTITLE_FONT, TITLE_FONT, draw_err, text_width};
use anyhow::Result;
use plotters::prelude::*;

/// `text` broken at spaces into lines of at most `width` px in the font of size `font`.
fn wrap(text: &str, width: u32, font: u32) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in text.split(' ') {
        match lines.last_mut() {
            Some(l) if text_width(&format!("{l} {word}"), font) <= width as i32 => {
                l.push(' ');
                l.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines.retain(|l| !l.is_empty());
    lines
}

/// The title and subtitle lines of a figure `width` px wide.
fn title_lines(title: &str, subtitle: &str, width: u32) -> (Vec<String>, Vec<String>) {
    let room = width.saturating_sub(40);
    (
        wrap(title, room, TITLE_FONT),
        wrap(subtitle, room, SUBTITLE_FONT),
    )
}

/// Height (px) of the title and subtitle block of a figure `width` px wide.
pub(crate) fn header_height(title: &str, subtitle: &str, width: u32) -> u32 {
    let (t, s) = title_lines(title, subtitle, width);
    16 + t.len() as u32 * (TITLE_FONT + 8) + s.len() as u32 * (SUBTITLE_FONT + 8)
}

/// Draw the title and subtitle centred at the top of `area`, broken into lines that fit.
pub(crate) fn draw_titles(area: &Area<'_>, title: &str, subtitle: &str) -> Result<()> {
    let (w, _) = area.dim_in_pixel();
    let centred = |size: u32| {
        ("sans-serif", size)
            .into_font()
            .color(&BLACK)
            .pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Top,
            ))
    };
    let (t, s) = title_lines(title, subtitle, w);
    let mut y = 10;
    for (lines, font) in [(t, TITLE_FONT), (s, SUBTITLE_FONT)] {
        for line in lines {
            area.draw_text(&line, &centred(font), (w as i32 / 2, y))
                .map_err(draw_err)?;
            y += font as i32 + 8;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::{SUBTITLE_FONT, text_width};

    #[test]
    fn long_titles_wrap_at_spaces() {
        let t = "the library's covariance estimator x how the two covariances combine; mean reward";
        let lines = wrap(t, 300, SUBTITLE_FONT);
        assert!(lines.len() > 1);
        assert_eq!(lines.join(" "), t);
        assert!(lines.iter().all(|l| text_width(l, SUBTITLE_FONT) <= 300));
        assert!(header_height("T", t, 300) > header_height("T", "short", 300));
    }
}
