//! Round tick values (1, 2 or 5 times a power of ten), their labels, and an axis with given ticks.
//!
//! **May use:** nothing of the crate.

use plotters::coord::ranged1d::Ranged;

/// Tick positions for `[lo, hi]`: multiples of a step of 1, 2 or 5 times a power of ten, about
/// `count` of them; with `integer`, the step is at least 1. Returns the ticks and the decimals
/// needed to print them.
pub fn ticks(lo: f64, hi: f64, count: usize, integer: bool) -> (Vec<f64>, usize) {
    let span = (hi - lo).abs().max(1e-12);
    let raw = span / count.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let mut step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    if integer {
        step = step.max(1.0).round();
    }
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    let ticks = (first..=last).map(|k| k as f64 * step).collect();
    let decimals = if step >= 1.0 {
        0
    } else {
        (-step.log10().floor()) as usize
    };
    (ticks, decimals)
}

/// A linear axis whose ticks are given (plotters' own choice can put ticks between integers).
#[derive(Debug, Clone)]
pub(crate) struct Ticked {
    lo: f64,
    hi: f64,
    ticks: Vec<f64>,
}

impl Ticked {
    pub(crate) fn new(lo: f64, hi: f64, ticks: &[f64]) -> Self {
        Self {
            lo,
            hi,
            ticks: ticks.to_vec(),
        }
    }
}

impl Ranged for Ticked {
    type FormatOption = plotters::coord::ranged1d::DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        plotters::coord::types::RangedCoordf64::from(self.lo..self.hi).map(value, limit)
    }

    fn key_points<H: plotters::coord::ranged1d::KeyPointHint>(&self, _hint: H) -> Vec<f64> {
        self.ticks.clone()
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

/// A tick's label with `decimals` decimals, never `-0.0`.
pub(crate) fn tick_label(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn ticks_are_nice_and_integer_when_asked() {
        assert_eq!(tick_label(-0.0001, 2), "0.00");
        assert_eq!(tick_label(-0.5, 1), "-0.5");
        let (t, d) = ticks(0.0, 200.0, 8, true);
        assert_eq!(t, [0.0, 50.0, 100.0, 150.0, 200.0]);
        assert_eq!(d, 0);
        // a short integer axis never gets fractional ticks
        let (t, d) = ticks(0.0, 2.0, 8, true);
        assert_eq!(t, [0.0, 1.0, 2.0]);
        assert_eq!(d, 0);
        let (t, d) = ticks(-2.83, -0.21, 8, false);
        assert_eq!(d, 1);
        assert!(t.iter().all(|x| (-2.83..=-0.21).contains(x)));
        assert!(t.len() >= 4 && t.len() <= 10, "{t:?}");
    }
}
