//! A run's session: the loop that answers every client message, over a learner whose shape is
//! erased behind a trait object, checkpointing after every accepted tell.
//!
//! **May use:** [`super::message`], [`super::wire`], [`super::spec`], `reprise_learn`.

use super::message::{ClientMsg, Outcome, ServerMsg, TellMsg};
use super::message::{Encoding, TimingMsg, Vectors};
use super::parse::parse;
use super::spec::{RunSpec, write_spec};
use super::wire::Wire;
use anyhow::{Context, Result, ensure};
use reprise_core::TransferInit;
use reprise_files::io::base64;
use reprise_files::io::skill_file::Provenance;
use reprise_files::io::skill_shapes;
use reprise_learn::checkpoint::State;
use reprise_learn::episodic::curve_csv;
use reprise_learn::learner::{Ask, Learner, Tell};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// What one message asks of the loop.
pub(super) enum Next {
    Continue,
    Finish(Outcome),
}

/// An [`Ask`] with its shape erased: samples row by row.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum FlatAsk {
    Iteration {
        iteration: usize,
        samples: Vec<f64>,
        mean: Vec<f64>,
    },
    /// The final evaluation, after `iterations` iterations told: the wire's `iteration` of it.
    Final { iterations: usize, mean: Vec<f64> },
}

impl FlatAsk {
    /// The ask of a learner that has told `iterations` iterations.
    fn of<const D: usize>(ask: Ask<D>, iterations: usize) -> Self {
        let flat = |v: &nalgebra::SVector<f64, D>| v.iter().copied().collect();
        match ask {
            Ask::Iteration {
                iteration,
                samples,
                mean,
            } => Self::Iteration {
                iteration,
                samples: samples.iter().flat_map(|s| s.iter().copied()).collect(),
                mean: flat(&mean),
            },
            Ask::Final { mean } => Self::Final {
                iterations,
                mean: flat(&mean),
            },
        }
    }
}

/// The wire form of an ask: the final one is `final`, at the iteration after the last, with no
/// samples.
fn ask_msg(ask: &FlatAsk, encoding: Encoding) -> ServerMsg<'_> {
    let (iteration, is_final, samples, mean): (_, _, &[f64], _) = match ask {
        FlatAsk::Iteration {
            iteration,
            samples,
            mean,
        } => (*iteration, false, samples, mean),
        FlatAsk::Final { iterations, mean } => (*iterations, true, &[], mean),
    };
    let d = mean.len().max(1);
    let (samples, mean) = match encoding {
        Encoding::Numbers => (
            Vectors::Numbers(samples.chunks(d).collect()),
            Vectors::One(mean),
        ),
        Encoding::Base64 => (
            Vectors::Base64(base64::encode_f64(samples.iter().copied())),
            Vectors::Base64(base64::encode_f64(mean.iter().copied())),
        ),
    };
    ServerMsg::Ask {
        iteration,
        is_final,
        samples,
        mean,
    }
}

/// The learner's [`Tell`] of a wire `tell`, read against the `pending` ask. To the final ask it is
/// [`Tell::Final`], provided it carries that ask's iteration, no returns, a finite return of the
/// mean and at most one failure; each refusal is worded as an iteration's (`iteration I: ...`), as
/// the wire numbers the final ask. To any other ask it is [`Tell::Iteration`], which the learner
/// checks (the iteration, the returns, a finished run).
fn learner_tell(tell: TellMsg, pending: Option<&FlatAsk>) -> Result<Tell> {
    let TellMsg {
        iteration,
        returns,
        mean_return,
        failed,
    } = tell;
    let Some(&FlatAsk::Final { iterations: it, .. }) = pending else {
        return Ok(Tell::Iteration {
            iteration,
            returns,
            mean_return,
            failed,
        });
    };
    ensure!(
        iteration == it,
        "returns for iteration {iteration}, but iteration {it} is pending"
    );
    ensure!(
        returns.is_empty(),
        "iteration {it}: {} returns for 0 samples (the final evaluation takes only the return of \
         the mean)",
        returns.len()
    );
    ensure!(
        mean_return.is_finite(),
        "iteration {it}: the return of the mean is {mean_return}"
    );
    ensure!(
        failed <= 1,
        "iteration {it}: {failed} failed evaluations of 1"
    );
    Ok(Tell::Final { mean_return })
}

/// The learner of a served run with its shape `D` erased, so that the session is compiled once
/// and only the learner (and core's numerics) once per supported `D`.
pub(super) trait Engine {
    fn ask(&mut self) -> Result<Option<FlatAsk>>;
    fn tell(&mut self, tell: &Tell) -> Result<()>;
    fn is_finished(&self) -> bool;
    fn iterations_done(&self) -> usize;
    fn state(&self) -> &State;
    fn save(&self, path: &Path) -> Result<()>;
    fn boxed(&self) -> Box<dyn Engine>;
}

impl<const D: usize> Engine for Learner<D> {
    fn ask(&mut self) -> Result<Option<FlatAsk>> {
        let ask = Learner::ask(self)?;
        Ok(ask.map(|a| FlatAsk::of(a, self.iterations_done())))
    }
    fn tell(&mut self, tell: &Tell) -> Result<()> {
        Learner::tell(self, tell)
    }
    fn is_finished(&self) -> bool {
        Learner::is_finished(self)
    }
    fn iterations_done(&self) -> usize {
        Learner::iterations_done(self)
    }
    fn state(&self) -> &State {
        Learner::state(self)
    }
    fn save(&self, path: &Path) -> Result<()> {
        Learner::save(self, path)
    }
    fn boxed(&self) -> Box<dyn Engine> {
        Box::new(self.clone())
    }
}

/// The learner of `spec` in `dir`: its checkpoint resumed, or started from `init` and saved at once
/// (so that a restart needs no `init`).
pub(super) fn engine<const D: usize>(
    dir: &Path,
    spec: &RunSpec,
    init: Option<&TransferInit<f64, D>>,
) -> Result<Box<dyn Engine>> {
    let ck = dir.join("checkpoint.json");
    let fingerprint = spec.fingerprint()?;
    let learner = match init {
        Some(init) if !ck.exists() => {
            let l = Learner::new(init, spec.config, &fingerprint)?;
            l.save(&ck)?;
            l
        }
        _ => Learner::<D>::resume(&ck, spec.config, &fingerprint)?,
    };
    Ok(Box::new(learner))
}

// ---------------------------------------------------------------------------------------------
// The session of a known shape

/// A served run of `D` weights.
pub(super) struct Session {
    dir: PathBuf,
    pub(super) spec: RunSpec,
    pub(super) learner: Box<dyn Engine>,
    timing: Timing,
}

/// Where this server process spent its time (the `timing` of `done`).
#[derive(Debug, Clone, Copy)]
struct Timing {
    started: Instant,
    /// Sampling and REPS updates.
    learner: Duration,
    /// Checkpoints (and the final skill file), written and flushed to disk.
    files: Duration,
    /// Weight vectors told (samples and means).
    evaluations: usize,
}

impl Timing {
    fn new() -> Self {
        Self {
            started: Instant::now(),
            learner: Duration::ZERO,
            files: Duration::ZERO,
            evaluations: 0,
        }
    }

    fn timed<T>(slot: &mut Duration, f: impl FnOnce() -> T) -> T {
        let t0 = Instant::now();
        let r = f();
        *slot += t0.elapsed();
        r
    }

    fn json(&self) -> TimingMsg {
        let total = self.started.elapsed();
        TimingMsg {
            evaluations: self.evaluations,
            total_s: total.as_secs_f64(),
            learner_s: self.learner.as_secs_f64(),
            files_s: self.files.as_secs_f64(),
            protocol_s: total
                .saturating_sub(self.learner + self.files)
                .as_secs_f64(),
        }
    }
}

impl Session {
    fn checkpoint(&self) -> PathBuf {
        self.dir.join("checkpoint.json")
    }

    pub(super) fn open(dir: &Path, spec: RunSpec, learner: Box<dyn Engine>) -> Result<Self> {
        write_spec(dir, &spec)?;
        Ok(Self {
            dir: dir.to_path_buf(),
            spec,
            learner,
            timing: Timing::new(),
        })
    }

    pub(super) fn pending(&self) -> Option<usize> {
        (!self.learner.is_finished()).then(|| self.learner.iterations_done())
    }

    fn done_msg(&self) -> ServerMsg<'static> {
        let s = self.learner.state();
        ServerMsg::Done {
            iterations: s.records.len(),
            start_return: s.records.first().map(|r| r.reward_of_mean),
            final_return: s.final_reward,
            skill: self.dir.join("skill.json").display().to_string(),
            checkpoint: self.checkpoint().display().to_string(),
            timing: self.timing.json(),
        }
    }

    fn done_outcome(&self) -> Outcome {
        Outcome::Done {
            skill: self.dir.join("skill.json"),
            final_return: self.learner.state().final_reward.unwrap_or(f64::NAN),
        }
    }

    /// The reply to `ask` (and to an accepted `init`): the pending ask, or `done`.
    fn reply_ask(&mut self, wire: &mut Wire<'_>) -> Result<Next> {
        let learner = &mut self.learner;
        match Timing::timed(&mut self.timing.learner, || learner.ask())? {
            Some(ask) => {
                wire.send(&ask_msg(&ask, wire.encoding))?;
                Ok(Next::Continue)
            }
            None => {
                wire.send(&self.done_msg())?;
                Ok(Next::Finish(self.done_outcome()))
            }
        }
    }

    /// Handle one message; an `Err` is refused (sent as `error`) and changed nothing.
    pub(super) fn handle(&mut self, msg: ClientMsg, wire: &mut Wire<'_>) -> Result<Next> {
        match msg {
            ClientMsg::Ask => self.reply_ask(wire),
            ClientMsg::Stop => {
                wire.send(&ServerMsg::Stopped {
                    pending: self.pending(),
                })?;
                Ok(Next::Finish(Outcome::Stopped))
            }
            ClientMsg::Init(init) => {
                ensure!(
                    self.spec.client_init(),
                    "this server's initial distribution is {}: it takes no init",
                    self.spec.source
                );
                let s = self.learner.state();
                ensure!(
                    init.mean == s.init_mean
                        && init.cov == s.init_cov
                        && Some(init.shape) == self.spec.shape,
                    "{} holds a run started from another initial distribution or shape; use another --out",
                    self.dir.display()
                );
                self.reply_ask(wire)
            }
            ClientMsg::Tell { tell, descriptor } => self.tell(tell, descriptor, wire),
        }
    }

    fn tell(
        &mut self,
        tell: TellMsg,
        descriptor: Option<Vec<[f64; 2]>>,
        wire: &mut Wire<'_>,
    ) -> Result<Next> {
        let mut next = self.learner.boxed();
        let pending = next.ask()?;
        if let Some(d) = &descriptor {
            ensure!(
                matches!(pending, Some(FlatAsk::Final { iterations, .. }) if tell.iteration == iterations),
                "a descriptor belongs to the final tell (the ask marked final, at iteration {} at \
                 the latest) only",
                self.spec.config.iterations
            );
            if let Some(n) = self.spec.descriptor_points {
                ensure!(
                    d.len() == n,
                    "the descriptor has {} points, this skill's has {n}",
                    d.len()
                );
            }
            if let Some(check) = wire.check_descriptor {
                check(d)?;
            }
        }
        let evaluations = tell.returns.len() + 1;
        let tell = learner_tell(tell, pending.as_ref())?;
        Timing::timed(&mut self.timing.learner, || next.tell(&tell))?;
        let mut files = self.timing.files;
        Timing::timed(&mut files, || -> Result<()> {
            if next.is_finished() {
                self.write_skill(next.state(), descriptor.as_deref())?;
            }
            next.save(&self.checkpoint())
        })?;
        self.timing.files = files;
        self.timing.evaluations += evaluations;
        self.learner = next;
        self.reply_ask(wire)
    }

    /// `skill.json` (the final search distribution) and `curve.csv`.
    fn write_skill(&self, s: &State, descriptor: Option<&[[f64; 2]]>) -> Result<()> {
        let shape = self
            .spec
            .shape
            .context("the run has no skill shape (serve.json is incomplete)")?;
        let mut file = skill_shapes::file(
            &self.spec.name,
            &shape,
            &s.mean,
            &s.cov,
            descriptor.unwrap_or(&self.spec.default_descriptor),
            reprise_files::io::skill_file::Estimator::Reps,
        )
        .context("the learned skill")?;
        if self.spec.dataset.is_some() || self.spec.provenance.is_some() {
            file.dataset.clone_from(&self.spec.dataset);
            file.provenance = self.spec.provenance.clone().map(|p| match p {
                Provenance::Learned { .. } => {
                    p.with_outcome(s.final_reward.unwrap_or(f64::NAN), s.records.len())
                }
                other => other,
            });
            file.checksum = file.compute_checksum();
        }
        file.save(&self.dir.join("skill.json"))?;
        reprise_files::io::atomic::write(
            &self.dir.join("curve.csv"),
            curve_csv(&s.records).as_bytes(),
        )
    }

    /// Answer messages until the run is done, stopped or the input ends.
    pub(super) fn run(&mut self, wire: &mut Wire<'_>) -> Result<Outcome> {
        let mut buf = Vec::new();
        loop {
            let Some(line) = wire.read_line(&mut buf)? else {
                return Ok(Outcome::EndOfInput);
            };
            let result = line.and_then(|l| {
                if l.trim().is_empty() {
                    return Ok(Next::Continue);
                }
                let msg = parse(&l)?;
                self.handle(msg, wire)
            });
            match result {
                Ok(Next::Continue) => {}
                Ok(Next::Finish(o)) => return Ok(o),
                Err(e) => refuse(wire, &e, self.pending())?,
            }
        }
    }
}

pub(super) fn refuse(wire: &mut Wire<'_>, e: &anyhow::Error, pending: Option<usize>) -> Result<()> {
    let message = format!("{e:#}");
    wire.log(&format!("refused: {message}"));
    wire.send(&ServerMsg::Error { message, pending })
}
