//! The bounds of a run and the per-dataset defaults: iterations and samples, the transfer's
//! scale `s`, the baseline's spread, the REPS settings, and the initialisations ([`Init`]).
//!
//! **May use:** [`crate::sim::dataset`], [`crate::learn`], `reprise_core`.

use crate::sim::dataset::Dataset;
use anyhow::{Context, Result, ensure};
use reprise_core::transfer;
use serde::Serialize;

/// The protocol's iterations per run (the paper's budget): the default of `learn`, `serve` and the
/// paper's sweep presets.
pub const ITERATIONS: usize = 200;
/// The protocol's samples per iteration: the default of every command that learns.
pub const SAMPLES: usize = 60;

/// The most REPS iterations of one run: 100 times the paper's 200 (a checkpoint keeps one record
/// per iteration, about 150 bytes each).
pub const MAX_ITERATIONS: usize = 20_000;
/// The most samples per iteration: a batch holds every sample's rollout at once (about 30 KiB
/// each, so 10 000 samples take about 300 MiB), and REPS needs far fewer than the 18 x 18
/// covariance's 171 parameters times 10.
pub const MAX_SAMPLES: usize = 10_000;
/// The fewest samples per iteration REPS can learn from.
pub const MIN_SAMPLES: usize = 2;

/// Standard deviation `sigma_r` (rad) of the random parameters `mu_r` of the baseline around
/// `mu_N`: the protocol's value, fixed before any result was seen ([`Setup::baseline_spread`](super::Setup::baseline_spread)).
pub const BASELINE_RANDOM_STD: f64 = 0.5;
/// The largest `sigma_r` a run accepts (rad): the widest joint range of the pusher.
pub const MAX_BASELINE_SPREAD: f64 = 5.4;

/// Whether `spread` is the protocol's `sigma_r`: a setup with it serialises as it did before the
/// setting existed, so the fingerprints of every run made at it are unchanged.
#[allow(clippy::trivially_copy_pass_by_ref)] // serde's `skip_serializing_if` passes a reference
pub fn is_protocol_spread(spread: &f64) -> bool {
    spread.to_bits() == BASELINE_RANDOM_STD.to_bits()
}

/// Check a baseline spread `sigma_r`: finite, in `[0, MAX_BASELINE_SPREAD]`.
///
/// # Errors
/// Naming the option and the bounds.
pub fn check_baseline_spread(spread: f64) -> Result<()> {
    ensure!(
        spread.is_finite() && (0.0..=MAX_BASELINE_SPREAD).contains(&spread),
        "--baseline-spread (sigma_r, rad) must be between 0 and {MAX_BASELINE_SPREAD} (the \
         widest joint range), got {}",
        crate::io::short(spread)
    );
    Ok(())
}
/// Covariance floor of every REPS update.
pub const REPS_FLOOR: f64 = 1e-8;

/// How the initial search distribution is made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Init {
    /// `(lambda mu_N + (1 - lambda) mu_r, s I)`.
    Baseline,
    /// `(mu_k, s I)`.
    Partial,
    /// `(mu_k, s / max(Sigma_k) Sigma_k)`.
    Full,
}

impl Init {
    /// Every initialisation, in the order of the enum.
    pub const ALL: [Self; 3] = [Self::Baseline, Self::Partial, Self::Full];

    /// Whether it transfers from the k nearest skills (every initialisation but the baseline).
    pub fn transfers(self) -> bool {
        self != Self::Baseline
    }

    /// The initialisation named `name` if it transfers ([`Init::transfers`]): `None` for
    /// `baseline` and for a name that is no initialisation's.
    pub fn transfer_named(name: &str) -> Option<Self> {
        name.parse::<Self>().ok().filter(|i| i.transfers())
    }

    /// The names of the initialisations that transfer, joined by `sep`: `partial or full` for
    /// `" or "`.
    pub fn transfers_named(sep: &str) -> String {
        let names: Vec<String> = Self::ALL
            .iter()
            .filter(|i| i.transfers())
            .map(ToString::to_string)
            .collect();
        names.join(sep)
    }
}

impl std::fmt::Display for Init {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Baseline => "baseline",
            Self::Partial => "partial",
            Self::Full => "full",
        })
    }
}

/// The one parser of an initialisation's name, the inverse of its `Display` (a label, `--init`).
impl std::str::FromStr for Init {
    type Err = anyhow::Error;

    fn from_str(s: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|i| i.to_string() == s)
            .with_context(|| {
                let names: Vec<String> = Self::ALL.iter().map(ToString::to_string).collect();
                format!("{s:?} is not an initialisation ({})", names.join(", "))
            })
    }
}

/// From this many source skills on, partial transfer uses [`Defaults::scale_partial_many`] and full
/// transfer [`Defaults::scale_full_many`]. Tuned
/// only at k = 2 and k = 9 (the paper's k = 1, 2, 9); 3 is where the mean stops being that of the
/// nearest pair.
pub const MANY_SKILLS: usize = 3;

/// Per-dataset defaults of the REPS settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Defaults {
    /// Scale `s` of partial transfer's `s I` from one or two skills (their mean is near the target).
    pub scale_partial: f64,
    /// Scale `s` of partial transfer's `s I` from [`MANY_SKILLS`] or more skills: their mean moves
    /// towards the library's average, far from the target (with all nine it is the same mean for
    /// every target), and the narrow search of one or two skills stalls there.
    pub scale_partial_many: f64,
    /// Scale `s` of the baseline's `s I`.
    pub scale_baseline: f64,
    /// Scale `s` of the full transfer's `s / max(Sigma_k) Sigma_k` from one skill (its own
    /// covariance).
    pub scale_full_one: f64,
    /// Scale `s` of the full transfer's `s / max(Sigma_k) Sigma_k` from two up to fewer than
    /// [`MANY_SKILLS`] skills.
    pub scale_full: f64,
    /// Scale `s` of full transfer from [`MANY_SKILLS`] or more skills: like partial transfer's, the
    /// mean is then far from the target and a wider search reaches the baseline's level sooner.
    pub scale_full_many: f64,
    /// KL bound `epsilon`.
    pub epsilon: f64,
    /// How full transfer combines `k >= 2` covariances.
    pub combine: CombineRule,
}

impl Defaults {
    /// The tuned defaults of a dataset (see the module docs).
    pub fn for_dataset(dataset: Dataset) -> Self {
        match dataset {
            Dataset::A => Self {
                scale_partial: 0.005,
                scale_partial_many: 0.5,
                scale_baseline: 0.2,
                scale_full_one: 1.0,
                scale_full: 0.5,
                scale_full_many: 1.0,
                epsilon: 0.5,
                combine: CombineRule::Mixture,
            },
            Dataset::B => Self {
                scale_partial: 0.05,
                scale_partial_many: 0.5,
                scale_baseline: 0.5,
                scale_full_one: 0.5,
                scale_full: 0.5,
                scale_full_many: 1.0,
                epsilon: 0.5,
                combine: CombineRule::Blend(10),
            },
        }
    }

    /// The default combination rule of a run: the dataset's rule for full transfer from `k >= 2`
    /// skills, and the mixture elsewhere, where every rule gives the same bits (partial transfer
    /// and the baseline use no covariance; one skill's covariance is its own under every rule).
    pub fn combine_for(&self, init: Init, k: usize) -> CombineRule {
        if init == Init::Full && k >= 2 {
            self.combine
        } else {
            CombineRule::Mixture
        }
    }

    /// The default scale of an initialisation from `k` source skills.
    pub fn scale(&self, init: Init, k: usize) -> f64 {
        match init {
            Init::Full if k >= MANY_SKILLS => self.scale_full_many,
            Init::Full if k <= 1 => self.scale_full_one,
            Init::Full => self.scale_full,
            Init::Partial if k >= MANY_SKILLS => self.scale_partial_many,
            Init::Partial => self.scale_partial,
            Init::Baseline => self.scale_baseline,
        }
    }
}

/// `--iterations` in `1..=MAX_ITERATIONS` and `--samples` in `MIN_SAMPLES..=MAX_SAMPLES`.
///
/// # Errors
/// The argument out of range, named.
pub fn check_run_size(iterations: usize, samples: usize) -> Result<()> {
    ensure!(
        (1..=MAX_ITERATIONS).contains(&iterations),
        "--iterations must be between 1 and {MAX_ITERATIONS}, got {iterations}"
    );
    ensure!(
        (MIN_SAMPLES..=MAX_SAMPLES).contains(&samples),
        "--samples must be between {MIN_SAMPLES} and {MAX_SAMPLES}, got {samples}"
    );
    Ok(())
}

/// The widest initial search of a run, as the scale `s`: a variance of `s` rad^2 per weight (the
/// full transfer's largest), so a standard deviation as wide as the robot's widest joint range
/// (the pusher's 5.4 rad: 29.16). The narrowest is [`REPS_FLOOR`], the variance REPS adds after
/// every update anyway.
pub fn max_scale() -> f64 {
    let widest = reprise_core::PLANAR_PUSHER
        .position_limits
        .iter()
        .map(|[lo, hi]| hi - lo)
        .fold(0.0, f64::max);
    widest * widest
}

/// `--scale s` between [`REPS_FLOOR`] and [`max_scale`].
///
/// # Errors
/// Naming `--scale` and both bounds.
pub fn check_scale(s: f64) -> Result<()> {
    check_scale_of("--scale", s)
}

/// The scale `s` (a variance, rad^2) of an initial search distribution, named `what` in the
/// message, between [`REPS_FLOOR`] and [`max_scale`]: [`check_scale`]'s rule.
///
/// # Errors
/// Naming `what` and both bounds.
pub fn check_scale_of(what: &str, s: f64) -> Result<()> {
    ensure!(
        s.is_finite() && (REPS_FLOOR..=max_scale()).contains(&s),
        "{what} must be between {REPS_FLOOR:e} (the covariance floor REPS adds at every update) \
         and {} (rad^2: a standard deviation as wide as the robot's widest joint range), got {}",
        max_scale(),
        crate::io::short(s)
    );
    Ok(())
}

/// How full transfer combines the selected skills' covariances ([`transfer::Combine`]); on the
/// command line and in cell ids `mixture`, `average` or `blendP` (the average plus `P` percent of
/// the spread of the means, `P` in 0-100).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CombineRule {
    /// The moment-matched mixture: the covariances plus the spread of the means.
    #[default]
    Mixture,
    /// The average of the covariances.
    Average,
    /// The average of the covariances plus this many percent (0-100) of the spread of the means.
    Blend(u8),
}

impl From<CombineRule> for transfer::Combine {
    fn from(c: CombineRule) -> Self {
        match c {
            CombineRule::Mixture => Self::Mixture,
            CombineRule::Average => Self::Average,
            CombineRule::Blend(percent) => Self::Blend { percent },
        }
    }
}

impl std::fmt::Display for CombineRule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Mixture => f.write_str("mixture"),
            Self::Average => f.write_str("average"),
            Self::Blend(p) => write!(f, "blend{p}"),
        }
    }
}

impl std::str::FromStr for CombineRule {
    type Err = anyhow::Error;

    fn from_str(s: &str) -> Result<Self> {
        match s {
            "mixture" => Ok(Self::Mixture),
            "average" => Ok(Self::Average),
            _ => {
                let p = s
                    .strip_prefix("blend")
                    .and_then(|p| p.parse::<u8>().ok())
                    .filter(|&p| p <= 100);
                p.map(Self::Blend).with_context(|| {
                    format!(
                        "combination rule {s:?}: expected mixture, average or blendP with P a \
                         percentage 0-100 (blend10: the average plus 10 % of the spread of the means)"
                    )
                })
            }
        }
    }
}
