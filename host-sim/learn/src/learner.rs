//! The ask/tell learner: episodic REPS (section III.B of the paper) with the evaluations done by the
//! caller — a simulation in the same process, a robot, another program — one iteration at a time.
//!
//! A run is `I` iterations and then one final evaluation, each an [`Ask`] answered by the [`Tell`]
//! of the same variant:
//!
//! ```text
//! ask()  -> Ask::Iteration { iteration: i, samples: S samples ~ N(mu_i, Sigma_i), mean: mu_i }
//! tell(&Tell::Iteration { iteration: i, returns: S returns, mean_return: the return of mu_i, failed })
//!        -> the update (REPS, or CMA-ES) -> N(mu_i+1, Sigma_i+1)
//! ...for i = 0, 1, ..., I - 1: I is the config's `iterations`, or fewer when its stop rule
//!    holds (crate::stop); then once:
//! ask()  -> Ask::Final { mean: the learned mean mu_I }              (evaluate it once)
//! tell(&Tell::Final { mean_return: the return of mu_I })  -> finished (State::final_reward)
//! ask()  -> None
//! ```
//!
//! A tell answers the pending ask: a tell of the other variant, of another iteration, or after the
//! run is finished is refused and changes nothing.
//!
//! Iteration `i` draws its samples with the PRNG stream `(seed, i)`
//! ([`reprise_core::Rng::with_stream`]) from the distribution it starts from, so asking again — after
//! a restart, from a [`State`] loaded from a checkpoint — gives the same samples bit for bit, and a run
//! resumed at any iteration equals an uninterrupted one. Returns are rewards (higher is better; the
//! pusher's return is `-cost`).
//!
//! The learner knows nothing of files beyond its [`State`], which the caller saves when it likes
//! ([`Learner::save`] after every tell keeps today's guarantee) and loads with [`Learner::open`].
//! The pending ask is not part of the state: it is drawn again from it.
//!
//! # Example
//! ```
//! use nalgebra::{SMatrix, SVector};
//! use reprise_core::TransferInit;
//! use reprise_learn::{Algorithm, Ask, Config, Learner, Tell};
//!
//! // maximise -||w - (1, 2)||^2 from N(0, I)
//! let f = |w: &SVector<f64, 2>| -(w - SVector::<f64, 2>::new(1.0, 2.0)).norm_squared();
//! let init = TransferInit { mean: SVector::zeros(), cov: SMatrix::<f64, 2, 2>::identity() };
//! let config = Config {
//!     iterations: 30,
//!     samples: 20,
//!     epsilon: 0.5,
//!     floor: 1e-8,
//!     seed: 7,
//!     stop: None,
//!     learner: Algorithm::Reps, // or Algorithm::CmaEs
//! };
//! let mut learner = Learner::new(&init, config, "doc example")?;
//! while let Some(ask) = learner.ask()? {
//!     let tell = match ask {
//!         Ask::Iteration { iteration, samples, mean } => Tell::Iteration {
//!             iteration,
//!             returns: samples.iter().map(f).collect(),
//!             mean_return: f(&mean),
//!             failed: 0,
//!         },
//!         Ask::Final { mean } => Tell::Final { mean_return: f(&mean) },
//!     };
//!     learner.tell(&tell)?;
//! }
//! let state = learner.state();
//! assert!(state.final_reward.unwrap() > 10.0 * state.records[0].reward_of_mean);
//! # Ok::<(), anyhow::Error>(())
//! ```

use crate::checkpoint::{CmaCheckpoint, IterationRecord, State, to_rows};
use crate::stop::StopRule;
use anyhow::{Context, Result, bail, ensure};
use nalgebra::{SMatrix, SVector};
use reprise_core::linalg::is_spd;
use reprise_core::{CmaEs, CmaParams, MvNormal, Rng, TransferInit, reps};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The update a learner performs after each iteration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Algorithm {
    /// Episodic REPS with the config's KL bound and covariance floor, the paper's learner
    /// ([`reps::update`]).
    #[default]
    Reps,
    /// CMA-ES ([`reprise_core::cmaes`]) with the tutorial's default parameters for the config's
    /// samples per iteration (its population), started from the initial distribution's scale and
    /// shape ([`CmaEs::from_gaussian`]); the KL bound and the floor do not apply.
    CmaEs,
}

impl Algorithm {
    /// The paper's learner (a config that leaves it out of its JSON means it).
    pub fn is_reps(&self) -> bool {
        *self == Self::Reps
    }

    /// Every algorithm, by its name.
    pub const ALL: [(Self, &'static str); 2] = [(Self::Reps, "reps"), (Self::CmaEs, "cma-es")];

    /// Its name, as the command line and the JSON spell it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Reps => "reps",
            Self::CmaEs => "cma-es",
        }
    }
}

impl std::fmt::Display for Algorithm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Algorithm {
    type Err = anyhow::Error;

    fn from_str(s: &str) -> Result<Self> {
        Self::ALL
            .iter()
            .find(|(_, name)| *name == s)
            .map(|(a, _)| *a)
            .ok_or_else(|| anyhow::anyhow!("unknown learner {s:?}: expected reps or cma-es"))
    }
}

/// The learner's settings of one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// REPS iterations.
    pub iterations: usize,
    /// Samples per iteration `S`.
    pub samples: usize,
    /// KL bound `epsilon`.
    pub epsilon: f64,
    /// Covariance floor added after every update.
    pub floor: f64,
    /// Seed of the run.
    pub seed: u64,
    /// Stop before `iterations` when the reward of the mean goes flat ([`StopRule`]); `None`: run
    /// every iteration, as the paper does.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stop: Option<StopRule>,
    /// The update: REPS (the paper's, and the default) or CMA-ES.
    #[serde(default, skip_serializing_if = "Algorithm::is_reps")]
    pub learner: Algorithm,
}

impl Config {
    /// Check the settings.
    ///
    /// # Errors
    /// Fewer than two samples, an `epsilon` that is not finite or below [`reps::MIN_EPSILON`], a
    /// `floor` that is not finite and non-negative, an invalid stop rule ([`StopRule::validate`])
    /// or one whose window is not below `iterations` (it could never stop the run).
    pub fn validate(&self) -> Result<()> {
        ensure!(
            self.samples >= 2,
            "--samples must be at least 2, got {}",
            self.samples
        );
        ensure!(
            self.epsilon.is_finite() && self.epsilon >= reps::MIN_EPSILON,
            "--epsilon must be finite and at least {:e} (the smallest KL bound REPS computes \
             accurately), got {}",
            reps::MIN_EPSILON,
            self.epsilon
        );
        ensure!(
            self.floor.is_finite() && self.floor >= 0.0,
            "the covariance floor must be finite and non-negative, got {}",
            self.floor
        );
        if let Some(rule) = &self.stop {
            rule.validate_for(self.iterations)?;
        }
        Ok(())
    }
}

impl std::fmt::Display for Config {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.learner {
            Algorithm::Reps => write!(
                f,
                "{} iterations of {} samples, epsilon {}, floor {}, seed {}",
                self.iterations, self.samples, self.epsilon, self.floor, self.seed
            )?,
            Algorithm::CmaEs => write!(
                f,
                "CMA-ES, {} iterations of {} samples, seed {}",
                self.iterations, self.samples, self.seed
            )?,
        }
        match &self.stop {
            Some(rule) => write!(f, ", stopping when {rule}"),
            None => Ok(()),
        }
    }
}

/// What the learner wants evaluated next: an iteration's samples, or, once every iteration is
/// told, the learned mean.
#[derive(Debug, Clone, PartialEq)]
pub enum Ask<const D: usize> {
    /// Iteration `iteration` (0-based): evaluate each sample and the mean they were drawn from,
    /// and answer with [`Tell::Iteration`].
    Iteration {
        /// The iteration, 0-based: the number of iterations told before it.
        iteration: usize,
        /// `S` samples of the search distribution (PRNG stream `(seed, iteration)`).
        samples: Vec<SVector<f64, D>>,
        /// The search mean the samples were drawn from.
        mean: SVector<f64, D>,
    },
    /// The final evaluation, after the last iteration (the config's `iterations`, or the one after
    /// which its stop rule held): evaluate the learned mean once, and answer with
    /// [`Tell::Final`].
    Final {
        /// The learned mean: the search mean the last update gave.
        mean: SVector<f64, D>,
    },
}

impl<const D: usize> Ask<D> {
    /// The mean to evaluate: the iteration's search mean, or the learned one.
    pub fn mean(&self) -> &SVector<f64, D> {
        match self {
            Self::Iteration { mean, .. } | Self::Final { mean } => mean,
        }
    }

    /// The tell of a return function that cannot fail, evaluated in this process: `f` of each
    /// sample and of the mean, no failures. (A rollout that can fail is an
    /// [`Objective`](crate::episodic::Objective) of [`episodic::run`](crate::episodic::run).)
    pub fn evaluate(&self, mut f: impl FnMut(&SVector<f64, D>) -> f64) -> Tell {
        match self {
            Self::Iteration {
                iteration,
                samples,
                mean,
            } => Tell::Iteration {
                iteration: *iteration,
                returns: samples.iter().map(&mut f).collect(),
                mean_return: f(mean),
                failed: 0,
            },
            Self::Final { mean } => Tell::Final {
                mean_return: f(mean),
            },
        }
    }
}

/// The evaluation of an [`Ask`], of the same variant.
#[derive(Debug, Clone, PartialEq)]
pub enum Tell {
    /// The evaluation of [`Ask::Iteration`]: performs the update.
    Iteration {
        /// The iteration of the ask this answers.
        iteration: usize,
        /// One return per sample, in the ask's order.
        returns: Vec<f64>,
        /// The return of the ask's mean.
        mean_return: f64,
        /// Failed evaluations among the samples and the mean (recorded, not used by the update).
        failed: usize,
    },
    /// The evaluation of [`Ask::Final`]: its one return, the run's final reward
    /// ([`State::final_reward`]). The state records no failure of this evaluation, so it carries
    /// no count of them.
    Final {
        /// The return of the learned mean.
        mean_return: f64,
    },
}

impl Tell {
    /// What the tell gives, for a refusal.
    fn what(&self) -> String {
        match self {
            Self::Iteration { iteration, .. } => format!("returns for iteration {iteration}"),
            Self::Final { .. } => "the return of the learned mean (the final tell)".to_string(),
        }
    }
}

/// The ask/tell learner over `D` parameters (see the module docs).
#[derive(Debug, Clone)]
pub struct Learner<const D: usize> {
    config: Config,
    state: State,
    mean: SVector<f64, D>,
    cov: SMatrix<f64, D, D>,
    /// The CMA-ES state and parameters of a CMA-ES run (`mean` and `cov` are its search
    /// distribution `N(m, sigma^2 C)`).
    cmaes: Option<(CmaEs<D>, CmaParams)>,
    pending: Option<Ask<D>>,
}

impl<const D: usize> Learner<D> {
    /// A learner at iteration 0, searching from `init`. The `fingerprint` names the run (its
    /// arguments); [`Learner::open`] refuses a checkpoint of another fingerprint.
    ///
    /// # Errors
    /// An invalid configuration ([`Config::validate`]), or an initial distribution with a
    /// non-finite value or a covariance that is not exactly symmetric and positive definite.
    pub fn new(init: &TransferInit<f64, D>, config: Config, fingerprint: &str) -> Result<Self> {
        Self::from_state(State::new(fingerprint, init), config)
            .context("the initial search distribution")
    }

    /// A learner continuing from `state` (a loaded checkpoint), after checking it: the checks of
    /// [`State::check`], then those that need `D` and the settings.
    ///
    /// # Errors
    /// An invalid configuration, an inconsistent state, a state of another shape than `D`, a
    /// covariance that is not positive definite, more records than `config.iterations`, a record's
    /// KL above `epsilon`, more failures than evaluations, or records that go on past the iteration
    /// after which the config's stop rule held.
    pub fn from_state(state: State, config: Config) -> Result<Self> {
        config.validate()?;
        state.check()?;
        let mean = state.mean()?;
        let cov = state.cov()?;
        let init_cov = state.init_cov::<D>()?;
        for (what, c) in [("init_cov", &init_cov), ("cov", &cov)] {
            ensure!(is_spd(c), "field `{what}` is not positive definite");
        }
        ensure!(
            state.records.len() <= config.iterations,
            "the state has {} iterations, more than the run's {}",
            state.records.len(),
            config.iterations
        );
        if let Some(rule) = config.stop {
            let rewards: Vec<f64> = state.records.iter().map(|r| r.reward_of_mean).collect();
            if let Some(t) = rule.stop_at(&rewards) {
                bail!(
                    "the state has {} iterations, but its stop rule ({rule}) held after iteration \
                     {}: it is not a run with this rule",
                    state.records.len(),
                    t + 1
                );
            }
        }
        let cmaes = cmaes_of(&state, &config, &mean, &cov)?;
        for (i, r) in state.records.iter().enumerate() {
            // REPS never exceeds its bound (the bisection keeps the side with KL <= epsilon)
            ensure!(
                !config.learner.is_reps() || r.kl <= config.epsilon,
                "record {i}: KL {} exceeds the bound {}",
                r.kl,
                config.epsilon
            );
            ensure!(
                r.failed <= config.samples + 1,
                "record {i}: {} failed evaluations of {}",
                r.failed,
                config.samples + 1
            );
        }
        let mut learner = Self {
            config,
            state,
            mean,
            cov,
            cmaes,
            pending: None,
        };
        if learner.iterating() {
            // the final reward of a shorter run does not belong to this one
            learner.state.final_reward = None;
        }
        Ok(learner)
    }

    /// Resume the checkpoint at `path` when it exists, else start from `init`. A checkpoint must
    /// have begun from `init` itself, bit for bit: the fingerprint names the arguments and the
    /// program's version, not every constant or source the initial distribution is computed from
    /// (the library's skills, the transfer), so a checkpoint written by a program that computes
    /// another start for the same arguments is refused here instead of being continued.
    ///
    /// # Errors
    /// An unreadable or malformed checkpoint, one of another fingerprint or of another initial
    /// distribution (naming the file), or as [`Learner::from_state`].
    pub fn open(
        path: &Path,
        init: &TransferInit<f64, D>,
        config: Config,
        fingerprint: &str,
    ) -> Result<Self> {
        if !path.exists() {
            return Self::new(init, config, fingerprint);
        }
        let learner = Self::resume(path, config, fingerprint)?;
        let stored = &learner.state;
        // bit for bit; the checkpoint's covariance is row by row, nalgebra's column-major
        let same = stored
            .init_mean
            .iter()
            .map(|x| x.to_bits())
            .eq(init.mean.iter().map(|x| x.to_bits()))
            && stored
                .init_cov
                .iter()
                .flatten()
                .map(|x| x.to_bits())
                .eq(init.cov.transpose().iter().map(|x| x.to_bits()));
        ensure!(
            same,
            "checkpoint {} began from another initial search distribution than this run computes \
             for the same arguments (the library or the program changed since it was written); \
             use another output folder",
            path.display()
        );
        Ok(learner)
    }

    /// Resume the checkpoint at `path`, which must exist and carry `fingerprint`.
    ///
    /// # Errors
    /// An unreadable, malformed or edited checkpoint ([`State::load`]), one of another fingerprint
    /// (naming the file), or as [`Learner::from_state`].
    pub fn resume(path: &Path, config: Config, fingerprint: &str) -> Result<Self> {
        let state = State::load(path)?;
        if state.fingerprint != fingerprint {
            bail!(
                "checkpoint {} belongs to a run with other arguments ({}); use another output folder",
                path.display(),
                state.fingerprint
            );
        }
        Self::from_state(state, config)
            .with_context(|| format!("checkpoint {} cannot be resumed", path.display()))
    }

    /// The settings.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The state (the checkpoint's contents).
    pub fn state(&self) -> &State {
        &self.state
    }

    /// The state, consuming the learner.
    pub fn into_state(self) -> State {
        self.state
    }

    /// The current search mean.
    pub fn mean(&self) -> &SVector<f64, D> {
        &self.mean
    }

    /// The current search covariance.
    pub fn cov(&self) -> &SMatrix<f64, D, D> {
        &self.cov
    }

    /// Iterations told so far.
    pub fn iterations_done(&self) -> usize {
        self.state.records.len()
    }

    /// The config's stop rule ended the run before its last iteration.
    pub fn stopped_early(&self) -> bool {
        self.state.records.len() < self.config.iterations && self.stopped()
    }

    /// The config's stop rule holds after the iterations told so far.
    fn stopped(&self) -> bool {
        self.config.stop.is_some_and(|rule| {
            let records = &self.state.records;
            let tail = &records[records.len().saturating_sub(rule.window)..];
            rule.stops(&tail.iter().map(|r| r.reward_of_mean).collect::<Vec<_>>())
        })
    }

    /// Iterations are still to be asked: fewer than `iterations` are told and the stop rule does
    /// not hold.
    fn iterating(&self) -> bool {
        self.state.records.len() < self.config.iterations && !self.stopped()
    }

    /// Every iteration (or, with a stop rule, every one until it held) and the final mean are told.
    pub fn is_finished(&self) -> bool {
        !self.iterating() && self.state.final_reward.is_some()
    }

    /// What to evaluate next, or `None` when finished. Asking again before telling returns the same
    /// ask.
    ///
    /// # Errors
    /// When the search distribution is not positive definite (naming the iteration).
    pub fn ask(&mut self) -> Result<Option<Ask<D>>> {
        if self.pending.is_none() {
            self.pending = self.make_ask()?;
        }
        Ok(self.pending.clone())
    }

    fn make_ask(&self) -> Result<Option<Ask<D>>> {
        if self.iterating() {
            let it = self.state.records.len();
            let dist = MvNormal::new(self.mean, &self.cov)
                .map_err(|e| anyhow::anyhow!("iteration {it}: search distribution: {e}"))?;
            let mut rng = Rng::with_stream(self.config.seed, it as u64);
            let samples = (0..self.config.samples)
                .map(|_| dist.sample(&mut rng))
                .collect();
            Ok(Some(Ask::Iteration {
                iteration: it,
                samples,
                mean: self.mean,
            }))
        } else if self.state.final_reward.is_none() {
            Ok(Some(Ask::Final { mean: self.mean }))
        } else {
            Ok(None)
        }
    }

    /// Tell the evaluation of the pending ask (asking first is not required: the pending iteration's
    /// samples are the same either way). An iteration's tell performs the update; the final tell
    /// records the reward of the learned mean.
    ///
    /// # Errors
    /// Nothing changes on error: a finished run, a tell of the other variant than the pending ask or
    /// for another iteration than the pending one, a wrong number of returns, a non-finite return
    /// (naming its index) or return of the mean, more failures than evaluations, or a failing
    /// update.
    pub fn tell(&mut self, tell: &Tell) -> Result<()> {
        let Some(ask) = self.ask()? else {
            bail!(
                "{}, but the run is finished ({} iterations{} and the final mean are told)",
                tell.what(),
                self.state.records.len(),
                if self.stopped_early() {
                    ", stopped by its rule,"
                } else {
                    ""
                }
            );
        };
        match (ask, tell) {
            (
                Ask::Iteration {
                    iteration, samples, ..
                },
                Tell::Iteration {
                    iteration: told,
                    returns,
                    mean_return,
                    failed,
                },
            ) => {
                ensure!(
                    *told == iteration,
                    "returns for iteration {told}, but iteration {iteration} is pending"
                );
                self.update(iteration, &samples, returns, *mean_return, *failed)
            }
            (Ask::Final { .. }, Tell::Final { mean_return }) => {
                ensure!(
                    mean_return.is_finite(),
                    "the final evaluation: the return of the learned mean is {mean_return}"
                );
                self.state.final_reward = Some(*mean_return);
                self.pending = None;
                Ok(())
            }
            (Ask::Iteration { iteration, .. }, Tell::Final { .. }) => bail!(
                "{}, but iteration {iteration} is pending (its samples are to be told first)",
                tell.what()
            ),
            (Ask::Final { .. }, Tell::Iteration { .. }) => bail!(
                "{}, but the run's {} iterations are told: the final evaluation of the learned \
                 mean is pending",
                tell.what(),
                self.state.records.len()
            ),
        }
    }

    /// The update of iteration `it` from the returns of its `samples`, after checking them; nothing
    /// changes on error.
    fn update(
        &mut self,
        it: usize,
        samples: &[SVector<f64, D>],
        returns: &[f64],
        mean_return: f64,
        failed: usize,
    ) -> Result<()> {
        ensure!(
            returns.len() == samples.len(),
            "iteration {it}: {} returns for {} samples",
            returns.len(),
            samples.len()
        );
        if let Some(i) = returns.iter().position(|r| !r.is_finite()) {
            bail!("iteration {it}: returns[{i}] is {}", returns[i]);
        }
        ensure!(
            mean_return.is_finite(),
            "iteration {it}: the return of the mean is {mean_return}"
        );
        ensure!(
            failed <= samples.len() + 1,
            "iteration {it}: {failed} failed evaluations of {}",
            samples.len() + 1
        );
        let (mean, cov, eta, kl) = match &mut self.cmaes {
            None => {
                let step = reps::update(samples, returns, self.config.epsilon, self.config.floor)
                    .map_err(|e| anyhow::anyhow!("iteration {it}: REPS update: {e}"))?;
                (step.mean, step.cov, step.eta, step.kl)
            }
            Some((es, params)) => {
                let mut next = es.clone();
                next.update(samples, returns, params)
                    .map_err(|e| anyhow::anyhow!("iteration {it}: CMA-ES update: {e}"))?;
                // `update` succeeds only with sigma^2 C positive definite (`CmaEs::validate`)
                let cov = next.search_covariance();
                let mean = next.mean;
                self.state.cmaes = Some(CmaCheckpoint::of(&next));
                *es = next;
                (mean, cov, f64::INFINITY, weights_kl(params))
            }
        };
        let best = returns.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        self.state.records.push(IterationRecord {
            iteration: it,
            mean_reward: returns.iter().sum::<f64>() / returns.len() as f64,
            reward_of_mean: mean_return,
            best_sample: best,
            eta,
            kl,
            failed,
        });
        self.state.mean = mean.iter().copied().collect();
        self.state.cov = to_rows(&cov);
        self.mean = mean;
        self.cov = cov;
        self.pending = None;
        Ok(())
    }

    /// Save the state atomically to `path` (the checkpoint).
    ///
    /// # Errors
    /// When the file cannot be written.
    pub fn save(&self, path: &Path) -> Result<()> {
        self.state.save(path)
    }
}

/// The KL of CMA-ES's recombination weights (the positive ones, normalised) against the uniform
/// weighting of the samples, `sum w ln(lambda w)`: what a CMA-ES record holds as its `kl`, beside
/// `eta = +inf` (no temperature: the weights come from the ranks), so that a record says how greedy
/// an update was in REPS's own terms. It depends on the population only.
fn weights_kl(params: &CmaParams) -> f64 {
    let lambda = params.lambda as f64;
    (0..params.mu)
        .map(|r| params.weight(r))
        .filter(|&w| w > 0.0)
        .map(|w| w * (lambda * w).ln())
        .sum()
}

/// The CMA-ES state of a state loaded for `config`: `None` in a REPS run (which must not carry one);
/// in a CMA-ES run the state's own, or, before the first iteration, one started from the initial
/// distribution. The state's search distribution must be the CMA-ES state's, bit for bit.
fn cmaes_of<const D: usize>(
    state: &State,
    config: &Config,
    mean: &SVector<f64, D>,
    cov: &SMatrix<f64, D, D>,
) -> Result<Option<(CmaEs<D>, CmaParams)>> {
    match (config.learner, &state.cmaes) {
        (Algorithm::Reps, None) => Ok(None),
        (Algorithm::Reps, Some(_)) => {
            bail!("the state holds a CMA-ES state (field `cmaes`), but the run learns with REPS")
        }
        (Algorithm::CmaEs, stored) => {
            let params = CmaParams::new(D, config.samples)
                .map_err(|e| anyhow::anyhow!("CMA-ES parameters: {e}"))?;
            let es = match stored {
                None => {
                    ensure!(
                        state.records.is_empty(),
                        "the state has {} iterations but no CMA-ES state (field `cmaes`): it is \
                         not a CMA-ES run",
                        state.records.len()
                    );
                    CmaEs::from_gaussian(*mean, cov)
                        .map_err(|e| anyhow::anyhow!("CMA-ES start: {e}"))?
                }
                Some(c) => {
                    ensure!(
                        c.generation == state.records.len() as u64,
                        "field `cmaes.generation` is {}, but the state has {} iterations",
                        c.generation,
                        state.records.len()
                    );
                    let es = c.state(*mean)?;
                    let same = es
                        .search_covariance()
                        .iter()
                        .zip(cov.iter())
                        .all(|(a, b)| a.to_bits() == b.to_bits());
                    ensure!(
                        same,
                        "field `cov` is not the CMA-ES search covariance sigma^2 C of field `cmaes`"
                    );
                    es
                }
            };
            Ok(Some((es, params)))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const D: usize = 3;
    type W = SVector<f64, D>;

    fn reward(w: &W) -> f64 {
        -(w - W::new(0.5, -0.25, 1.0)).norm_squared()
    }

    fn config(iterations: usize) -> Config {
        Config {
            iterations,
            samples: 8,
            epsilon: 0.5,
            floor: 1e-9,
            seed: 3,
            stop: None,
            learner: Algorithm::Reps,
        }
    }

    fn learner(iterations: usize) -> Learner<D> {
        let init = TransferInit {
            mean: W::zeros(),
            cov: SMatrix::<f64, D, D>::identity() * 0.3,
        };
        Learner::new(&init, config(iterations), "test").unwrap()
    }

    fn answer(ask: &Ask<D>) -> Tell {
        match ask {
            Ask::Iteration {
                iteration,
                samples,
                mean,
            } => Tell::Iteration {
                iteration: *iteration,
                returns: samples.iter().map(reward).collect(),
                mean_return: reward(mean),
                failed: 0,
            },
            Ask::Final { mean } => Tell::Final {
                mean_return: reward(mean),
            },
        }
    }

    /// `Ask::evaluate` tells what the hand-written answer tells, for every ask of a run and
    /// its final one.
    #[test]
    fn evaluate_tells_each_sample_and_the_mean() {
        let mut l = learner(3);
        let mut finals = 0;
        while let Some(ask) = l.ask().unwrap() {
            let tell = ask.evaluate(reward);
            assert_eq!(tell, answer(&ask));
            finals += usize::from(matches!(tell, Tell::Final { .. }));
            l.tell(&tell).unwrap();
        }
        assert_eq!(finals, 1);
    }

    /// The samples of an iteration's ask.
    fn samples(ask: &Ask<D>) -> &[W] {
        match ask {
            Ask::Iteration { samples, .. } => samples,
            Ask::Final { .. } => panic!("the final ask has no samples"),
        }
    }

    fn finish(l: &mut Learner<D>) {
        while let Some(ask) = l.ask().unwrap() {
            l.tell(&answer(&ask)).unwrap();
        }
    }

    #[test]
    fn asking_twice_gives_the_same_samples() {
        let mut l = learner(4);
        let a = l.ask().unwrap().unwrap();
        let b = l.ask().unwrap().unwrap();
        assert_eq!(a, b);
        assert_eq!(samples(&a).len(), 8);
        // and a learner made afresh from the same state draws them again
        let mut again = Learner::<D>::from_state(l.state().clone(), config(4)).unwrap();
        assert_eq!(again.ask().unwrap().unwrap(), a);
    }

    #[test]
    fn runs_to_the_final_evaluation_and_improves() {
        let mut l = learner(10);
        let mut n = 0;
        while let Some(ask) = l.ask().unwrap() {
            match &ask {
                Ask::Iteration { iteration, .. } => assert_eq!(*iteration, n),
                Ask::Final { mean } => assert_eq!((n, mean), (10, l.mean())),
            }
            l.tell(&answer(&ask)).unwrap();
            n += 1;
        }
        assert_eq!(n, 11);
        assert!(l.is_finished());
        let s = l.state();
        assert_eq!(s.records.len(), 10);
        assert_eq!(s.final_reward, Some(reward(l.mean())));
        assert!(s.final_reward.unwrap() > s.records[0].reward_of_mean);
    }

    #[test]
    fn resuming_from_any_iteration_is_bit_identical() {
        let mut full = learner(6);
        finish(&mut full);
        for stop in 0..=6 {
            let mut l = learner(6);
            for _ in 0..stop {
                let ask = l.ask().unwrap().unwrap();
                l.tell(&answer(&ask)).unwrap();
            }
            let text = serde_json::to_string(l.state()).unwrap();
            let state: State = serde_json::from_str(&text).unwrap();
            let mut resumed = Learner::<D>::from_state(state, config(6)).unwrap();
            finish(&mut resumed);
            assert_eq!(resumed.state(), full.state(), "resumed at {stop}");
        }
    }

    #[test]
    fn a_bad_tell_is_refused_and_changes_nothing() {
        let mut l = learner(3);
        let ask = l.ask().unwrap().unwrap();
        let before = l.state().clone();
        let good = answer(&ask);
        let err = |l: &mut Learner<D>, t: Tell| format!("{:#}", l.tell(&t).unwrap_err());
        let returns = samples(&ask).iter().map(reward).collect::<Vec<_>>();
        let mean_return = reward(ask.mean());
        let tell = |iteration, returns: &[f64], mean_return, failed| Tell::Iteration {
            iteration,
            returns: returns.to_vec(),
            mean_return,
            failed,
        };
        assert_eq!(tell(0, &returns, mean_return, 0), good);

        assert!(
            err(&mut l, tell(0, &returns[..7], mean_return, 0)).contains("7 returns for 8 samples")
        );
        let mut r = returns.clone();
        r[5] = f64::NAN;
        assert!(err(&mut l, tell(0, &r, mean_return, 0)).contains("returns[5] is NaN"));
        let mut r = returns.clone();
        r[2] = f64::NEG_INFINITY;
        assert!(err(&mut l, tell(0, &r, mean_return, 0)).contains("returns[2] is -inf"));
        assert!(
            err(&mut l, tell(0, &returns, f64::INFINITY, 0)).contains("return of the mean is inf")
        );
        assert!(
            err(&mut l, tell(1, &returns, mean_return, 0))
                .contains("returns for iteration 1, but iteration 0 is pending")
        );
        assert!(
            err(&mut l, tell(0, &returns, mean_return, 10)).contains("10 failed evaluations of 9")
        );
        // the final tell before the last iteration
        let e = err(&mut l, Tell::Final { mean_return });
        assert!(
            e.contains(
                "the return of the learned mean (the final tell), but iteration 0 is pending"
            ),
            "{e}"
        );

        assert_eq!(l.state(), &before);
        assert_eq!(l.ask().unwrap().unwrap(), ask);
        l.tell(&good).unwrap();
        assert_eq!(l.iterations_done(), 1);
    }

    #[test]
    fn the_final_ask_takes_the_final_tell_only_and_nothing_after_it() {
        let mut l = learner(1);
        let ask = l.ask().unwrap().unwrap();
        l.tell(&answer(&ask)).unwrap();
        let last = l.ask().unwrap().unwrap();
        assert_eq!(last, Ask::Final { mean: *l.mean() });
        let before = l.state().clone();
        let err = |l: &mut Learner<D>, t: Tell| format!("{:#}", l.tell(&t).unwrap_err());
        // an iteration's returns, again or for the iteration after the last
        for iteration in [0, 1] {
            let e = err(
                &mut l,
                Tell::Iteration {
                    iteration,
                    returns: vec![0.0; 8],
                    mean_return: 0.0,
                    failed: 0,
                },
            );
            assert!(
                e.contains(&format!(
                    "returns for iteration {iteration}, but the run's 1 iterations are told: the \
                     final evaluation of the learned mean is pending"
                )),
                "{e}"
            );
        }
        let e = err(
            &mut l,
            Tell::Final {
                mean_return: f64::NAN,
            },
        );
        assert!(
            e.contains("the final evaluation: the return of the learned mean is NaN"),
            "{e}"
        );
        assert_eq!(l.state(), &before);
        assert_eq!(l.ask().unwrap().unwrap(), last);
        l.tell(&answer(&last)).unwrap();
        assert_eq!(l.state().final_reward, Some(reward(l.mean())));
        assert!(l.ask().unwrap().is_none());
        for t in [answer(&last), answer(&ask)] {
            let e = err(&mut l, t);
            assert!(
                e.contains("but the run is finished (1 iterations and the final mean are told)"),
                "{e}"
            );
        }
    }

    #[test]
    fn a_bad_configuration_or_state_is_refused() {
        let init = TransferInit {
            mean: W::zeros(),
            cov: SMatrix::<f64, D, D>::identity(),
        };
        let bad = Config {
            samples: 1,
            ..config(2)
        };
        let e = Learner::new(&init, bad, "x").unwrap_err();
        assert!(format!("{e:#}").contains("at least 2"));
        let mut l = learner(2);
        finish(&mut l);
        // a state of another shape
        let e = Learner::<4>::from_state(l.state().clone(), config(2)).unwrap_err();
        assert!(format!("{e:#}").contains("expected 4"), "{e:#}");
        // more iterations than the run has
        let e = Learner::<D>::from_state(l.state().clone(), config(1)).unwrap_err();
        assert!(format!("{e:#}").contains("more than the run's 1"), "{e:#}");
    }

    #[test]
    fn a_checkpoint_of_another_start_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("checkpoint.json");
        let mut l = learner(3);
        let ask = l.ask().unwrap().unwrap();
        l.tell(&answer(&ask)).unwrap();
        l.state().save(&path).unwrap();
        let init = TransferInit {
            mean: W::zeros(),
            cov: SMatrix::<f64, D, D>::identity() * 0.3,
        };
        // the same start resumes after its iteration
        let resumed = Learner::open(&path, &init, config(3), "test").unwrap();
        assert_eq!(resumed.iterations_done(), 1);
        // one bit of the mean, or an off-diagonal entry of the covariance, differs: refused
        let mut mean = init.clone();
        mean.mean[2] = f64::from_bits(mean.mean[2].to_bits() + 1);
        let mut cov = init.clone();
        cov.cov[(0, 1)] = 1e-3;
        cov.cov[(1, 0)] = 1e-3;
        for other in [mean, cov] {
            let e = Learner::open(&path, &other, config(3), "test").unwrap_err();
            assert!(
                format!("{e:#}").contains("began from another initial search distribution"),
                "{e:#}"
            );
        }
    }

    /// The quadratic's run of `iterations` with the stop rule `stop`, to its end.
    fn run_with(iterations: usize, stop: Option<StopRule>) -> Learner<D> {
        let init = TransferInit {
            mean: W::zeros(),
            cov: SMatrix::<f64, D, D>::identity() * 0.3,
        };
        let mut l = Learner::new(
            &init,
            Config {
                stop,
                ..config(iterations)
            },
            "test",
        )
        .unwrap();
        finish(&mut l);
        l
    }

    #[test]
    fn a_stopped_run_is_the_prefix_of_the_run_without_the_rule() {
        let full = run_with(60, None);
        let curve: Vec<f64> = full
            .state()
            .records
            .iter()
            .map(|r| r.reward_of_mean)
            .collect();
        for rule in [
            StopRule {
                window: 5,
                tol: 1e-3,
            },
            StopRule {
                window: 3,
                tol: 1e-2,
            },
            StopRule {
                window: 10,
                tol: 3e-4,
            },
        ] {
            let t = rule.stop_at(&curve).expect("the rule stops this run");
            let stopped = run_with(60, Some(rule));
            let s = stopped.state();
            assert!(stopped.is_finished() && stopped.stopped_early(), "{rule}");
            assert_eq!(s.records, full.state().records[..=t], "{rule}");
            // the learned mean is the one the update of iteration t gave: the full run's r_(t+1)
            assert_eq!(s.final_reward, Some(curve[t + 1]), "{rule}");
            assert_eq!(s.final_reward, Some(reward(stopped.mean())));
        }
        // a rule that never holds changes nothing
        let never = run_with(
            60,
            Some(StopRule {
                window: 59,
                tol: 1e-300,
            }),
        );
        assert!(!never.stopped_early());
        assert_eq!(never.state(), full.state());
    }

    #[test]
    fn a_stopped_run_resumes_bit_identically_from_any_iteration_and_stays_finished() {
        let rule = Some(StopRule {
            window: 5,
            tol: 1e-3,
        });
        let full = run_with(60, rule);
        let done = full.iterations_done();
        assert!(done < 60);
        for at in 0..=done {
            // the state after `at` iterations is the prefix, whether or not the rule ran it (the
            // shorter run's final reward is not this run's: from_state drops it while iterating)
            let mut l = run_with(at, None);
            let text = serde_json::to_string(l.state()).unwrap();
            let state: State = serde_json::from_str(&text).unwrap();
            l = Learner::<D>::from_state(
                state,
                Config {
                    stop: rule,
                    ..config(60)
                },
            )
            .unwrap();
            finish(&mut l);
            assert_eq!(l.state(), full.state(), "resumed at {at}");
        }
        // the finished stopped state keeps its final reward when loaded again
        let again = Learner::<D>::from_state(
            full.state().clone(),
            Config {
                stop: rule,
                ..config(60)
            },
        );
        let mut again = again.unwrap();
        assert!(again.is_finished());
        assert!(again.ask().unwrap().is_none());
        let e = format!(
            "{:#}",
            again.tell(&Tell::Final { mean_return: 0.0 }).unwrap_err()
        );
        assert!(e.contains("stopped by its rule"), "{e}");
        // without the rule the same state is a shorter run, which goes on
        let mut on = Learner::<D>::from_state(full.state().clone(), config(60)).unwrap();
        assert!(!on.is_finished());
        finish(&mut on);
        assert_eq!(on.state(), run_with(60, None).state());
        // a state that ran past the point where the rule held is not a run with the rule
        let past = run_with(60, None);
        let e = Learner::<D>::from_state(
            past.state().clone(),
            Config {
                stop: rule,
                ..config(60)
            },
        );
        let e = format!("{:#}", e.unwrap_err());
        assert!(e.contains(&format!("held after iteration {done}")), "{e}");
        // a bad rule is refused
        let bad = Config {
            stop: Some(StopRule {
                window: 1,
                tol: 0.1,
            }),
            ..config(60)
        };
        let e = Learner::<D>::from_state(full.state().clone(), bad).unwrap_err();
        assert!(format!("{e:#}").contains("--stop-window"), "{e:#}");
    }

    #[test]
    fn a_longer_run_continues_a_finished_one() {
        let mut short = learner(2);
        finish(&mut short);
        let mut long = Learner::<D>::from_state(short.state().clone(), config(4)).unwrap();
        assert!(!long.is_finished());
        finish(&mut long);
        let mut direct = learner(4);
        finish(&mut direct);
        assert_eq!(long.state(), direct.state());
    }

    fn cmaes_config(iterations: usize) -> Config {
        Config {
            learner: Algorithm::CmaEs,
            ..config(iterations)
        }
    }

    fn cmaes_learner(iterations: usize) -> Learner<D> {
        let init = TransferInit {
            mean: W::zeros(),
            cov: SMatrix::<f64, D, D>::identity() * 0.3,
        };
        Learner::new(&init, cmaes_config(iterations), "test").unwrap()
    }

    /// The learner's CMA-ES is the core's, fed the learner's own samples: the same states bit for
    /// bit, and on the quadratic it ends far above REPS at the same budget.
    #[test]
    fn cmaes_is_the_cores_update_of_the_learners_samples() {
        let mut l = cmaes_learner(40);
        let params = CmaParams::new(D, 8).unwrap();
        let mut es = CmaEs::from_gaussian(W::zeros(), &(SMatrix::identity() * 0.3)).unwrap();
        while let Some(ask) = l.ask().unwrap() {
            let tell = answer(&ask);
            l.tell(&tell).unwrap();
            if let (Ask::Iteration { samples, .. }, Tell::Iteration { returns, .. }) = (&ask, &tell)
            {
                es.update(samples, returns, &params).unwrap();
                assert_eq!(l.mean(), &es.mean);
                assert_eq!(l.cov(), &es.search_covariance());
                assert_eq!(l.state().cmaes, Some(CmaCheckpoint::of(&es)));
            }
        }
        let cma = l.state().final_reward.unwrap();
        let mut reps = learner(40);
        finish(&mut reps);
        let reps = reps.state().final_reward.unwrap();
        assert!(
            cma > -1e-6 && cma > 100.0 * reps,
            "CMA-ES {cma}, REPS {reps}"
        );
        // a record's kl is the recombination weights' KL against uniform, the same every iteration
        let r = &l.state().records;
        assert!(
            r.iter()
                .all(|x| x.eta == f64::INFINITY && x.kl == r[0].kl && x.kl > 0.0)
        );
    }

    #[test]
    fn a_cmaes_run_resumes_bit_identically_from_any_iteration() {
        let mut full = cmaes_learner(6);
        finish(&mut full);
        for at in 0..=6 {
            let mut l = cmaes_learner(6);
            for _ in 0..at {
                let ask = l.ask().unwrap().unwrap();
                l.tell(&answer(&ask)).unwrap();
            }
            // through JSON, as a checkpoint file is
            let text = serde_json::to_string(l.state()).unwrap();
            let state: State = serde_json::from_str(&text).unwrap();
            let mut resumed = Learner::<D>::from_state(state, cmaes_config(6)).unwrap();
            finish(&mut resumed);
            assert_eq!(resumed.state(), full.state(), "resumed at {at}");
        }
        // a REPS run's checkpoint has no CMA-ES field (its files are what they were)
        let mut reps = learner(2);
        finish(&mut reps);
        assert!(
            !serde_json::to_string(reps.state())
                .unwrap()
                .contains("cmaes")
        );
    }

    #[test]
    fn a_state_of_the_other_learner_or_edited_is_refused() {
        let mut l = cmaes_learner(4);
        for _ in 0..2 {
            let ask = l.ask().unwrap().unwrap();
            l.tell(&answer(&ask)).unwrap();
        }
        let err = |state: State, config: Config| {
            format!("{:#}", Learner::<D>::from_state(state, config).unwrap_err())
        };
        let e = err(l.state().clone(), config(4));
        assert!(e.contains("learns with REPS"), "{e}");
        let mut reps = learner(4);
        finish(&mut reps);
        let e = err(reps.state().clone(), cmaes_config(4));
        assert!(e.contains("no CMA-ES state"), "{e}");
        let mut edited = l.state().clone();
        edited.cov[0][0] *= 1.5;
        let e = err(edited, cmaes_config(4));
        assert!(e.contains("is not the CMA-ES search covariance"), "{e}");
        let mut edited = l.state().clone();
        if let Some(c) = edited.cmaes.as_mut() {
            c.generation = 7;
        }
        let e = err(edited, cmaes_config(4));
        assert!(e.contains("`cmaes.generation` is 7"), "{e}");
        let mut edited = l.state().clone();
        if let Some(c) = edited.cmaes.as_mut() {
            c.sigma = -1.0;
        }
        let e = err(edited, cmaes_config(4));
        assert!(e.contains("field `cmaes`"), "{e}");
        assert_eq!("cma-es".parse::<Algorithm>().unwrap(), Algorithm::CmaEs);
        assert!("cmaes".parse::<Algorithm>().is_err());
    }
}
