//! The summary's setting labels ([`Label`]): which runs of a sweep a row of `summary.csv` pools,
//! printed and parsed here and nowhere else.
//!
//! ```text
//! large k=K INIT            the k-NN choice of K skills from all nine     large baseline
//! small N=K k=K INIT        every source set of K skills                  small N=K baseline
//! all k=K INIT              every run with K sources (Figure 4)           all baseline
//! large k=2 full [ml, average]   the ablation: the library's estimator and the combination rule
//! ```
//!
//! The printed form is `summary.csv`'s `setting` column, which the committed summaries hold: it
//! does not change. Beside it a sweep writes `settings.csv`, each label with its parts as typed
//! columns ([`COLUMNS`], [`Label::columns`]), which the analysis scripts of `docs/results` select
//! rows by: no one but this module prints or parses a label.
//!
//! **May use:** [`crate::eval::experiment`] (`Init`, `CombineRule`).

use crate::eval::experiment::{CombineRule, Init};
use anyhow::{Context, Result, bail};

/// The source sets a label pools.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Library {
    /// The large library: the nine other skills, k-NN choosing `k` of them.
    Large,
    /// Every source set of `n` skills (the small library, N = k).
    Small(usize),
    /// Every source set, grouped by the number of sources (Figure 4).
    All,
}

/// What the runs of a label start from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Setting {
    /// The baseline (no transfer).
    Baseline,
    /// Partial or full transfer from `k` skills, and in the ablation its variant.
    Transfer {
        /// Skills transferred.
        k: usize,
        /// Partial or full.
        init: Init,
        /// The ablation's library estimator (its tag: `ml`, `iw`) and combination rule.
        variant: Option<(&'static str, CombineRule)>,
    },
}

/// A summary label: a library and a setting.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Label {
    /// The source sets.
    pub library: Library,
    /// The start.
    pub setting: Setting,
}

/// The estimator tags a label may carry.
const TAGS: [&str; 3] = ["ml", "iw", "reps"];

/// The typed columns of a label in `settings.csv`, after the label itself (its `setting`), in
/// the order [`Label::columns`] gives their values.
pub const COLUMNS: [&str; 6] = [
    "library",
    "library_size",
    "k",
    "init",
    "estimator",
    "combine",
];

impl Label {
    /// The runs that define each target's baseline level: the baseline on the large library.
    pub const LARGE_BASELINE: Self = Self::baseline(Library::Large);

    /// The baseline of `library`.
    pub const fn baseline(library: Library) -> Self {
        Self {
            library,
            setting: Setting::Baseline,
        }
    }

    /// Transfer `init` from `k` skills of `library`.
    pub const fn transfer(library: Library, k: usize, init: Init) -> Self {
        Self {
            library,
            setting: Setting::Transfer {
                k,
                init,
                variant: None,
            },
        }
    }

    /// The ablation's variant of a transfer label: the estimator's tag and the rule.
    #[must_use]
    pub fn with_variant(self, tag: &'static str, combine: CombineRule) -> Self {
        match self.setting {
            Setting::Transfer { k, init, .. } => Self {
                setting: Setting::Transfer {
                    k,
                    init,
                    variant: Some((tag, combine)),
                },
                ..self
            },
            Setting::Baseline => self,
        }
    }
}

impl Label {
    /// The label's values of [`COLUMNS`]: the library (`large`, `small` or `all`), the size N of a
    /// small library, the skills transferred `k`, the start (`baseline`, `partial` or `full`), and
    /// the ablation variant's estimator tag (`ml`, `iw`) and combination rule (`mixture`,
    /// `average`, `blendP`). A value the label does not name is empty: the size of the large
    /// library and of `all`, a baseline's `k`, the variant of a label without one (its runs use
    /// the plan's estimator and the dataset's rule).
    pub fn columns(&self) -> [String; 6] {
        let (library, size) = match self.library {
            Library::Large => ("large", String::new()),
            Library::Small(n) => ("small", n.to_string()),
            Library::All => ("all", String::new()),
        };
        let (k, init, estimator, combine) = match self.setting {
            Setting::Baseline => (String::new(), "baseline".to_string(), "", String::new()),
            Setting::Transfer { k, init, variant } => {
                let (tag, rule) = variant.map_or(("", String::new()), |(t, c)| (t, c.to_string()));
                (k.to_string(), init.to_string(), tag, rule)
            }
        };
        [
            library.to_string(),
            size,
            k,
            init,
            estimator.to_string(),
            combine,
        ]
    }
}

impl std::fmt::Display for Label {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.library {
            Library::Large => f.write_str("large")?,
            Library::Small(n) => write!(f, "small N={n}")?,
            Library::All => f.write_str("all")?,
        }
        match self.setting {
            Setting::Baseline => f.write_str(" baseline"),
            Setting::Transfer { k, init, variant } => {
                write!(f, " k={k} {init}")?;
                match variant {
                    Some((tag, combine)) => write!(f, " [{tag}, {combine}]"),
                    None => Ok(()),
                }
            }
        }
    }
}

impl std::str::FromStr for Label {
    type Err = anyhow::Error;
    fn from_str(s: &str) -> Result<Self> {
        let bad = || format!("summary label {s:?}");
        let number = |t: &str, key: &str| -> Result<usize> {
            t.strip_prefix(key)
                .and_then(|n| n.parse().ok())
                .with_context(|| format!("{}: expected {key}NUMBER, not {t:?}", bad()))
        };
        let (head, variant) = match s.split_once(" [") {
            Some((head, rest)) => {
                let inner = rest
                    .strip_suffix(']')
                    .with_context(|| format!("{}: the variant has no closing ]", bad()))?;
                let (tag, combine) = inner
                    .split_once(", ")
                    .with_context(|| format!("{}: the variant is not [TAG, RULE]", bad()))?;
                let tag = TAGS.into_iter().find(|t| *t == tag).with_context(|| {
                    format!("{}: estimator {tag:?} is not ml, iw or reps", bad())
                })?;
                let combine = combine
                    .parse::<CombineRule>()
                    .map_err(|e| anyhow::anyhow!("{}: {e}", bad()))?;
                (head, Some((tag, combine)))
            }
            None => (s, None),
        };
        let words: Vec<&str> = head.split(' ').collect();
        let (library, rest) = match words.as_slice() {
            ["large", rest @ ..] => (Library::Large, rest),
            ["all", rest @ ..] => (Library::All, rest),
            ["small", n, rest @ ..] => (Library::Small(number(n, "N=")?), rest),
            _ => bail!("{}: expected large, small N=K or all first", bad()),
        };
        let setting = match rest {
            ["baseline"] if variant.is_none() => Setting::Baseline,
            [k, init] => {
                let init = Init::transfer_named(init).with_context(|| {
                    format!(
                        "{}: {init:?} is not {}",
                        bad(),
                        Init::transfers_named(" or ")
                    )
                })?;
                Setting::Transfer {
                    k: number(k, "k=")?,
                    init,
                    variant,
                }
            }
            _ => bail!(
                "{}: expected baseline or k=K {}",
                bad(),
                Init::transfers_named("|")
            ),
        };
        Ok(Self { library, setting })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every label prints as it parses, and the printed forms are the committed summaries'.
    #[test]
    fn labels_print_as_they_parse() {
        let cases = [
            (Label::LARGE_BASELINE, "large baseline"),
            (Label::baseline(Library::Small(2)), "small N=2 baseline"),
            (Label::baseline(Library::All), "all baseline"),
            (
                Label::transfer(Library::Large, 9, Init::Partial),
                "large k=9 partial",
            ),
            (
                Label::transfer(Library::Small(1), 1, Init::Full),
                "small N=1 k=1 full",
            ),
            (Label::transfer(Library::All, 2, Init::Full), "all k=2 full"),
            (
                Label::transfer(Library::Large, 2, Init::Full)
                    .with_variant("iw", CombineRule::Average),
                "large k=2 full [iw, average]",
            ),
            (
                Label::transfer(Library::Large, 2, Init::Full)
                    .with_variant("ml", CombineRule::Blend(10)),
                "large k=2 full [ml, blend10]",
            ),
        ];
        for (label, text) in cases {
            assert_eq!(label.to_string(), text);
            assert_eq!(text.parse::<Label>().unwrap(), label, "{text}");
        }
    }

    /// The typed columns of every kind of label, and no two labels with the same columns.
    #[test]
    fn labels_have_their_parts_as_columns() {
        let full2 = Label::transfer(Library::Large, 2, Init::Full);
        let cases = [
            (Label::LARGE_BASELINE, ["large", "", "", "baseline", "", ""]),
            (
                Label::baseline(Library::Small(2)),
                ["small", "2", "", "baseline", "", ""],
            ),
            (
                Label::baseline(Library::All),
                ["all", "", "", "baseline", "", ""],
            ),
            (
                Label::transfer(Library::Large, 9, Init::Partial),
                ["large", "", "9", "partial", "", ""],
            ),
            (
                Label::transfer(Library::Small(1), 1, Init::Full),
                ["small", "1", "1", "full", "", ""],
            ),
            (
                Label::transfer(Library::All, 2, Init::Full),
                ["all", "", "2", "full", "", ""],
            ),
            (full2, ["large", "", "2", "full", "", ""]),
            (
                full2.with_variant("iw", CombineRule::Average),
                ["large", "", "2", "full", "iw", "average"],
            ),
            (
                full2.with_variant("ml", CombineRule::Blend(10)),
                ["large", "", "2", "full", "ml", "blend10"],
            ),
        ];
        let mut seen = std::collections::HashSet::new();
        for (label, columns) in cases {
            assert_eq!(label.columns(), columns.map(String::from), "{label}");
            assert!(seen.insert(label.columns()), "{label}: columns taken");
        }
        assert_eq!(COLUMNS.len(), Label::LARGE_BASELINE.columns().len());
    }

    /// A text that is no label is refused, naming it.
    #[test]
    fn other_texts_are_no_labels() {
        for bad in [
            "",
            "large",
            "large k=2",
            "large k=x full",
            "large k=2 baseline",
            "medium k=2 full",
            "small k=2 full",
            "large baseline [ml, mixture]",
            "large k=2 full [xx, mixture]",
            "large k=2 full [ml, mixture",
            "large k=2 full [ml mixture]",
            "large k=2 full [ml, blend]",
        ] {
            let e = bad.parse::<Label>().unwrap_err().to_string();
            assert!(e.contains(&format!("{bad:?}")), "{bad}: {e}");
        }
    }
}
