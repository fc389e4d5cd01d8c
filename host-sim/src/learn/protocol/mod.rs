//! Learning driven by another process: the ask/tell protocol of `reprise serve`, JSON lines over a
//! byte stream (the server's stdin and stdout). Reprise sends samples; the client — a robot's
//! driver, a simulator in Python — evaluates them and answers their returns. `docs/api.md` is the
//! client's reference, with a transcript.
//!
//! ```text
//! server                                   client
//! hello {needs_init, dimension, ...}  -->
//!                                     <--  init {mean, cov, joints, ...}   (only if needs_init)
//!                                     <--  ask {}                          (otherwise)
//! ask {iteration, final, samples, mean} -->
//!                                     <--  tell {iteration, returns, mean_return}
//! ask {iteration + 1, ...}            -->  ... and after the final tell:
//! done {final_return, skill, ...}     -->  (the server exits)
//! ```
//!
//! Every client message gets exactly one reply: `init` → `ask` (or `done`), `ask` → `ask` (the
//! pending one, the same samples however often asked) or `done`, `tell` → the next `ask` or
//! `done`, `stop` → `stopped`; a message that is refused gets `error` naming what is wrong and
//! changes nothing. End of input ends the server, as `stop` does.
//!
//! **Resumable from either side.** The learner's state is checkpointed (`DIR/checkpoint.json`) after
//! every accepted tell, before the reply. A restarted client sends `ask` (or its `init` again, which
//! is accepted when it is the run's own) and gets the pending iteration's samples, bit for bit the
//! ones sent before; a restarted server with the same arguments and folder resumes from the
//! checkpoint. What a run is — its settings, where its initial distribution came from, the skill's
//! shape — is `DIR/serve.json`, written at its start; a server started on a folder of another run
//! refuses it.
//!
//! **Shapes.** The learner is `Learner<D>`; a server whose initial distribution is known at start
//! (a skill file, a dataset target) has its `D`, and one that takes the client's `init` picks `D`
//! from it among `1..=`[`MAX_DIMENSION`]. The session itself sees the learner through a trait
//! object with the shape erased, so only the learner is compiled once per `D`.
//!
//! **May use:** [`crate::learn`] (the learner, its state), [`crate::io`] (atomic writes, skill files of
//! any shape), `serde_json`.

use crate::io::base64;
use crate::io::skill_file::Provenance;
use crate::io::skill_shapes::{self, Shape};
use crate::learn::checkpoint::State;
use crate::learn::episodic::curve_csv;
use crate::learn::learner::{Ask, Config, Learner, Tell};
use anyhow::{Context, Result, anyhow, bail, ensure};
use nalgebra::{SMatrix, SVector};
use reprise_core::TransferInit;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The `protocol` field of `hello` and `serve.json`.
pub const PROTOCOL: &str = "reprise-asktell";
/// The protocol version.
pub const VERSION: u32 = 1;
/// The largest number of weights a client's `init` may have (the learner's dispatch,
/// [`reprise_learn::dimensions!`]).
pub use reprise_learn::dispatch::MAX_DIMENSION;
/// The longest line read; a longer one is refused (and skipped).
pub const MAX_LINE_BYTES: usize = 16 << 20;

/// What a served run writes into its folder.
pub const RUN_FILES: [&str; 4] = ["serve.json", "checkpoint.json", "skill.json", "curve.csv"];

/// What a served run is: `DIR/serve.json`. A restart must agree with it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Always [`PROTOCOL`].
    pub protocol: String,
    /// Always [`VERSION`].
    pub version: u32,
    /// The program that serves it (`CARGO_PKG_VERSION`): a checkpoint of another build is refused.
    pub program: String,
    /// REPS settings.
    pub config: Config,
    /// Where the initial distribution comes from, in words: a skill file and its checksum, a
    /// dataset target and transfer, or `client`.
    pub source: String,
    /// The name written into `skill.json`.
    pub name: String,
    /// The ProMP shape of the learned skill (from the client's `init` when `source` is `client`).
    pub shape: Option<Shape>,
    /// The number of weights (from the client's `init` when `source` is `client`).
    pub dimension: Option<usize>,
    /// The number of descriptor points a client's final descriptor must have (`None`: any).
    pub descriptor_points: Option<usize>,
    /// The descriptor written into `skill.json` when the client sends none.
    pub default_descriptor: Vec<[f64; 2]>,
    /// The dataset whose scene the learned skill belongs to, written into `skill.json` (a
    /// dataset target's run; `None` otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dataset: Option<String>,
    /// Where the learned skill comes from, written into `skill.json`; a `learned` provenance gets
    /// the run's final return as its `final_reward`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub provenance: Option<Provenance>,
}

impl RunSpec {
    /// The initial distribution comes from the client.
    pub fn client_init(&self) -> bool {
        self.source == "client"
    }

    fn fingerprint(&self) -> Result<String> {
        serde_json::to_string(self).context("cannot serialise serve.json")
    }

    /// The spec without what the client's `init` completes (to compare a restart's arguments).
    fn arguments(&self) -> Self {
        let mut s = self.clone();
        if s.client_init() {
            s.shape = None;
            s.dimension = None;
        }
        s
    }
}

/// How a served run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Finished: `skill.json` written.
    Done {
        /// The learned skill.
        skill: PathBuf,
        /// The reward of the final mean.
        final_return: f64,
    },
    /// The client sent `stop`.
    Stopped,
    /// The input ended (the client went away); the checkpoint holds everything told.
    EndOfInput,
}

// ---------------------------------------------------------------------------------------------
// Messages

/// Messages of the server.
#[derive(Debug, Serialize)]
#[serde(tag = "type", rename_all = "lowercase")]
enum ServerMsg<'a> {
    Hello {
        protocol: &'static str,
        version: u32,
        needs_init: bool,
        dimension: Option<usize>,
        samples: usize,
        iterations: usize,
        iterations_done: usize,
        finished: bool,
        encoding: Encoding,
    },
    Ask {
        iteration: usize,
        #[serde(rename = "final")]
        is_final: bool,
        samples: Vectors<'a>,
        mean: Vectors<'a>,
    },
    Done {
        iterations: usize,
        start_return: Option<f64>,
        final_return: Option<f64>,
        skill: String,
        checkpoint: String,
        timing: TimingMsg,
    },
    Stopped {
        pending: Option<usize>,
    },
    Error {
        message: String,
        pending: Option<usize>,
    },
}

/// A client's initial distribution and skill shape.
#[derive(Debug, Clone, PartialEq)]
pub struct InitMsg {
    /// The initial mean.
    pub mean: Vec<f64>,
    /// The initial covariance, row by row.
    pub cov: Vec<Vec<f64>>,
    /// The skill's shape.
    pub shape: Shape,
}

/// What the caller of [`serve_client_init`] requires of a client's `init` beyond its shapes (the
/// robot's profile, the learner's bounds), checked before it is accepted: `Err` is sent to the
/// client as the refusal.
pub type InitCheck<'a> = &'a dyn Fn(&InitMsg) -> Result<()>;

/// What a final tell's descriptor must satisfy ([`Wire::check_descriptor`]): `Err` is sent to the
/// client as the refusal.
pub type DescriptorCheck<'a> = &'a dyn Fn(&[[f64; 2]]) -> Result<()>;

/// Messages of the client.
#[derive(Debug, Clone, PartialEq)]
enum ClientMsg {
    Init(InitMsg),
    Ask,
    Tell {
        tell: Tell,
        descriptor: Option<Vec<[f64; 2]>>,
    },
    Stop,
}

/// Bare `NaN`, `Infinity` and `-Infinity` (which Python's `json` writes) outside strings become the
/// strings `"NaN"`, … so that the line parses and the value is refused by name, not as bad JSON.
fn quote_non_finite(line: &str) -> std::borrow::Cow<'_, str> {
    if !(line.contains("NaN") || line.contains("Infinity")) {
        return std::borrow::Cow::Borrowed(line);
    }
    let mut out = String::with_capacity(line.len() + 16);
    let (mut in_string, mut escaped) = (false, false);
    let mut rest = line;
    while let Some(c) = rest.chars().next() {
        if in_string {
            if escaped {
                escaped = false;
            } else if c == '\\' {
                escaped = true;
            } else if c == '"' {
                in_string = false;
            }
        } else if c == '"' {
            in_string = true;
        } else if let Some(token) = ["-Infinity", "Infinity", "NaN"]
            .into_iter()
            .find(|t| rest.starts_with(t))
        {
            out.push('"');
            out.push_str(token);
            out.push('"');
            rest = &rest[token.len()..];
            continue;
        }
        out.push(c);
        rest = &rest[c.len_utf8()..];
    }
    std::borrow::Cow::Owned(out)
}

fn number(v: &Value, what: &str) -> Result<f64> {
    match v {
        Value::Number(n) => n
            .as_f64()
            .with_context(|| format!("`{what}` is not a number")),
        Value::String(s) if s == "NaN" => Ok(f64::NAN),
        Value::String(s) if s == "Infinity" => Ok(f64::INFINITY),
        Value::String(s) if s == "-Infinity" => Ok(f64::NEG_INFINITY),
        _ => bail!("`{what}` is not a number"),
    }
}

fn finite(v: &Value, what: &str) -> Result<f64> {
    let x = number(v, what)?;
    ensure!(x.is_finite(), "`{what}` is {x}");
    Ok(x)
}

fn count(v: &Value, what: &str) -> Result<usize> {
    v.as_u64()
        .and_then(|n| usize::try_from(n).ok())
        .with_context(|| format!("`{what}` is not a non-negative integer"))
}

fn array<'a>(v: &'a Value, what: &str) -> Result<&'a Vec<Value>> {
    v.as_array()
        .with_context(|| format!("`{what}` is not an array"))
}

fn field<'a>(m: &'a Map<String, Value>, kind: &str, name: &str) -> Result<&'a Value> {
    m.get(name)
        .with_context(|| format!("{kind} has no field `{name}`"))
}

fn only_fields(m: &Map<String, Value>, kind: &str, allowed: &[&str]) -> Result<()> {
    for k in m.keys() {
        ensure!(
            k == "type" || allowed.contains(&k.as_str()),
            "{kind} has an unknown field `{k}` (it takes {})",
            if allowed.is_empty() {
                "none".to_string()
            } else {
                allowed.join(", ")
            }
        );
    }
    Ok(())
}

fn points(v: &Value, what: &str) -> Result<Vec<[f64; 2]>> {
    array(v, what)?
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let xy = array(p, &format!("{what}[{i}]"))?;
            ensure!(xy.len() == 2, "`{what}[{i}]` is not a point [x, y]");
            Ok([
                finite(&xy[0], &format!("{what}[{i}][0]"))?,
                finite(&xy[1], &format!("{what}[{i}][1]"))?,
            ])
        })
        .collect()
}

/// Parse one line of the client.
fn parse(line: &str) -> Result<ClientMsg> {
    let text = quote_non_finite(line);
    let v: Value = serde_json::from_str(&text).context("the line is not valid JSON")?;
    let m = v
        .as_object()
        .context("the line is not a JSON object {\"type\": ...}")?;
    let kind = m
        .get("type")
        .context("the message has no field `type`")?
        .as_str()
        .context("field `type` is not a string")?;
    match kind {
        "ask" => {
            only_fields(m, "ask", &[])?;
            Ok(ClientMsg::Ask)
        }
        "stop" => {
            only_fields(m, "stop", &[])?;
            Ok(ClientMsg::Stop)
        }
        "tell" => {
            only_fields(
                m,
                "tell",
                &[
                    "iteration",
                    "returns",
                    "mean_return",
                    "failed",
                    "descriptor",
                ],
            )?;
            let returns = match field(m, "tell", "returns")? {
                Value::String(b) => base64::decode_f64(b).context("`returns`")?,
                r => array(r, "returns")?
                    .iter()
                    .enumerate()
                    .map(|(i, r)| number(r, &format!("returns[{i}]")))
                    .collect::<Result<Vec<f64>>>()?,
            };
            let tell = Tell {
                iteration: count(field(m, "tell", "iteration")?, "iteration")?,
                returns,
                mean_return: number(field(m, "tell", "mean_return")?, "mean_return")?,
                failed: m.get("failed").map_or(Ok(0), |f| count(f, "failed"))?,
            };
            let descriptor = m
                .get("descriptor")
                .map(|d| points(d, "descriptor"))
                .transpose()?;
            Ok(ClientMsg::Tell { tell, descriptor })
        }
        "init" => {
            only_fields(
                m,
                "init",
                &[
                    "mean",
                    "cov",
                    "joints",
                    "basis_per_joint",
                    "duration_s",
                    "basis_width",
                    "obs_var",
                ],
            )?;
            let mean = array(field(m, "init", "mean")?, "mean")?
                .iter()
                .enumerate()
                .map(|(i, x)| finite(x, &format!("mean[{i}]")))
                .collect::<Result<Vec<f64>>>()?;
            let cov = array(field(m, "init", "cov")?, "cov")?
                .iter()
                .enumerate()
                .map(|(r, row)| {
                    array(row, &format!("cov[{r}]"))?
                        .iter()
                        .enumerate()
                        .map(|(c, x)| finite(x, &format!("cov[{r}][{c}]")))
                        .collect::<Result<Vec<f64>>>()
                })
                .collect::<Result<Vec<Vec<f64>>>>()?;
            let joints = count(field(m, "init", "joints")?, "joints")?;
            let basis = count(field(m, "init", "basis_per_joint")?, "basis_per_joint")?;
            let duration = number(field(m, "init", "duration_s")?, "duration_s")?;
            let obs_var = m.get("obs_var").map_or(Ok(0.0), |v| number(v, "obs_var"))?;
            let mut shape = Shape::with_default_width(joints, basis, duration, obs_var);
            if let Some(w) = m.get("basis_width") {
                shape.basis_width = number(w, "basis_width")?;
            }
            Ok(ClientMsg::Init(InitMsg { mean, cov, shape }))
        }
        other => bail!("unknown message type {other:?} (a client sends init, ask, tell or stop)"),
    }
}

// ---------------------------------------------------------------------------------------------
// Transport

/// How vectors travel in `ask` messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Encoding {
    /// JSON arrays of numbers (read back bit-exactly).
    #[default]
    Numbers,
    /// Base64 of the little-endian f64 bytes, samples row by row ([`crate::io::base64`]): about
    /// 30 times faster for a Python client to decode.
    Base64,
}

impl std::str::FromStr for Encoding {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "numbers" => Ok(Self::Numbers),
            "base64" => Ok(Self::Base64),
            other => Err(format!("encoding {other:?} is neither numbers nor base64")),
        }
    }
}

/// The server's side of the byte stream: where messages come from and go to, the log, and the
/// encoding of vectors.
pub struct Wire<'a> {
    /// The client's messages, one per line.
    pub input: &'a mut dyn BufRead,
    /// The server's messages, one per line (flushed after each).
    pub output: &'a mut dyn Write,
    /// What the server does, for a human (stderr).
    pub log: &'a mut dyn FnMut(&str),
    /// How `ask` carries its vectors.
    pub encoding: Encoding,
    /// What a final tell's descriptor must satisfy beyond its number of points (the scene's
    /// table, for a skill of the pusher), checked before the tell is accepted; `None`: nothing.
    pub check_descriptor: Option<DescriptorCheck<'a>>,
}

impl Wire<'_> {
    /// One line of input: `Ok(None)` at the end, `Err` for a line that cannot be a message (too
    /// long, not UTF-8), which is skipped.
    fn read_line(&mut self, buf: &mut Vec<u8>) -> Result<Option<Result<String>>> {
        buf.clear();
        let n = std::io::Read::take(&mut *self.input, MAX_LINE_BYTES as u64 + 1)
            .read_until(b'\n', buf)
            .context("cannot read the client's input")?;
        if n == 0 {
            return Ok(None);
        }
        if buf.last() != Some(&b'\n') && buf.len() > MAX_LINE_BYTES {
            // skip the rest of the line
            let mut rest = Vec::new();
            self.input
                .read_until(b'\n', &mut rest)
                .context("cannot read the client's input")?;
            return Ok(Some(Err(anyhow!(
                "the line is longer than {MAX_LINE_BYTES} bytes"
            ))));
        }
        Ok(Some(
            String::from_utf8(std::mem::take(buf)).map_err(|_| anyhow!("the line is not UTF-8")),
        ))
    }

    fn send(&mut self, msg: &ServerMsg<'_>) -> Result<()> {
        serde_json::to_writer(&mut *self.output, msg).context("cannot write to the client")?;
        self.output
            .write_all(b"\n")
            .and_then(|()| self.output.flush())
            .context("cannot write to the client")
    }

    fn log(&mut self, line: &str) {
        (self.log)(line);
    }
}

/// What one message asks of the loop.
enum Next {
    Continue,
    Finish(Outcome),
}

/// Vectors of an `ask`: numbers, or one base64 string.
#[derive(Debug, Serialize)]
#[serde(untagged)]
enum Vectors<'a> {
    Numbers(Vec<&'a [f64]>),
    One(&'a [f64]),
    Base64(String),
}

/// An ask with its shape erased: samples row by row.
#[derive(Debug, Clone, PartialEq)]
struct FlatAsk {
    iteration: usize,
    is_final: bool,
    samples: Vec<f64>,
    mean: Vec<f64>,
}

impl<const D: usize> From<Ask<D>> for FlatAsk {
    fn from(a: Ask<D>) -> Self {
        Self {
            iteration: a.iteration,
            is_final: a.is_final,
            samples: a.samples.iter().flat_map(|s| s.iter().copied()).collect(),
            mean: a.mean.iter().copied().collect(),
        }
    }
}

/// The wire form of an ask.
fn ask_msg(ask: &FlatAsk, encoding: Encoding) -> ServerMsg<'_> {
    let d = ask.mean.len().max(1);
    let (samples, mean) = match encoding {
        Encoding::Numbers => (
            Vectors::Numbers(ask.samples.chunks(d).collect()),
            Vectors::One(&ask.mean),
        ),
        Encoding::Base64 => (
            Vectors::Base64(base64::encode_f64(ask.samples.iter().copied())),
            Vectors::Base64(base64::encode_f64(ask.mean.iter().copied())),
        ),
    };
    ServerMsg::Ask {
        iteration: ask.iteration,
        is_final: ask.is_final,
        samples,
        mean,
    }
}

/// The learner of a served run with its shape `D` erased, so that the session is compiled once
/// and only the learner (and core's numerics) once per supported `D`.
trait Engine {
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
        Ok(Learner::ask(self)?.map(FlatAsk::from))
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
fn engine<const D: usize>(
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
struct Session {
    dir: PathBuf,
    spec: RunSpec,
    learner: Box<dyn Engine>,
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

/// The `timing` field of `done`: this server process's wall time since it started, split.
#[derive(Debug, Serialize)]
struct TimingMsg {
    evaluations: usize,
    total_s: f64,
    learner_s: f64,
    files_s: f64,
    /// Everything else: reading, parsing and writing messages, and waiting for the client.
    protocol_s: f64,
}

impl Session {
    fn checkpoint(&self) -> PathBuf {
        self.dir.join("checkpoint.json")
    }

    fn open(dir: &Path, spec: RunSpec, learner: Box<dyn Engine>) -> Result<Self> {
        write_spec(dir, &spec)?;
        Ok(Self {
            dir: dir.to_path_buf(),
            spec,
            learner,
            timing: Timing::new(),
        })
    }

    fn pending(&self) -> Option<usize> {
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
    fn handle(&mut self, msg: ClientMsg, wire: &mut Wire<'_>) -> Result<Next> {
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
            ClientMsg::Tell { tell, descriptor } => self.tell(&tell, descriptor, wire),
        }
    }

    fn tell(
        &mut self,
        tell: &Tell,
        descriptor: Option<Vec<[f64; 2]>>,
        wire: &mut Wire<'_>,
    ) -> Result<Next> {
        let mut next = self.learner.boxed();
        let is_final = next.ask()?.is_some_and(|a| a.is_final);
        if let Some(d) = &descriptor {
            ensure!(
                is_final && tell.iteration == next.iterations_done(),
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
        Timing::timed(&mut self.timing.learner, || next.tell(tell))?;
        let mut files = self.timing.files;
        Timing::timed(&mut files, || -> Result<()> {
            if next.is_finished() {
                self.write_skill(next.state(), descriptor.as_deref())?;
            }
            next.save(&self.checkpoint())
        })?;
        self.timing.files = files;
        self.timing.evaluations += tell.returns.len() + 1;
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
            crate::io::skill_file::Estimator::Reps,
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
        crate::io::atomic::write(
            &self.dir.join("curve.csv"),
            curve_csv(&s.records).as_bytes(),
        )
    }

    /// Answer messages until the run is done, stopped or the input ends.
    fn run(&mut self, wire: &mut Wire<'_>) -> Result<Outcome> {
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

fn refuse(wire: &mut Wire<'_>, e: &anyhow::Error, pending: Option<usize>) -> Result<()> {
    let message = format!("{e:#}");
    wire.log(&format!("refused: {message}"));
    wire.send(&ServerMsg::Error { message, pending })
}

fn spec_path(dir: &Path) -> PathBuf {
    dir.join("serve.json")
}

/// The longest `serve.json` read.
const MAX_SPEC_BYTES: u64 = 1 << 20;

fn read_spec(dir: &Path) -> Result<Option<RunSpec>> {
    let p = spec_path(dir);
    if std::fs::symlink_metadata(&p).is_err() {
        return Ok(None);
    }
    let text = crate::io::read_capped(&p, MAX_SPEC_BYTES, "run description")?;
    serde_json::from_str(&text)
        .map(Some)
        .with_context(|| format!("{} is malformed", p.display()))
}

fn write_spec(dir: &Path, spec: &RunSpec) -> Result<()> {
    let mut text = serde_json::to_string_pretty(spec).context("cannot serialise serve.json")?;
    text.push('\n');
    let p = spec_path(dir);
    if crate::io::read_capped(&p, MAX_SPEC_BYTES, "run description").is_ok_and(|old| old == text) {
        return Ok(());
    }
    crate::io::atomic::write(&p, text.as_bytes())
}

/// The fields of two specs' arguments that differ, by name.
fn differences(a: &RunSpec, b: &RunSpec) -> Vec<&'static str> {
    let (a, b) = (a.arguments(), b.arguments());
    [
        (
            "protocol",
            a.protocol != b.protocol || a.version != b.version,
        ),
        ("program version", a.program != b.program),
        (
            "settings (iterations, samples, epsilon, floor, seed, stop rule)",
            a.config != b.config,
        ),
        ("initial distribution", a.source != b.source),
        ("skill name", a.name != b.name),
        (
            "skill shape",
            a.shape != b.shape || a.dimension != b.dimension,
        ),
        (
            "descriptor",
            a.descriptor_points != b.descriptor_points
                || a.default_descriptor != b.default_descriptor,
        ),
    ]
    .into_iter()
    .filter(|(_, differs)| *differs)
    .map(|(name, _)| name)
    .collect()
}

/// Refuse a folder that holds another run than `spec` describes.
fn check_folder(dir: &Path, spec: &RunSpec) -> Result<Option<RunSpec>> {
    let Some(old) = read_spec(dir)? else {
        return Ok(None);
    };
    let diff = differences(&old, spec);
    ensure!(
        diff.is_empty(),
        "{} holds a served run whose {} differ from these arguments (it was served by reprise {}: {}, from {}); use another --out",
        dir.display(),
        diff.join(", "),
        old.program,
        old.config,
        old.source
    );
    Ok(Some(old))
}

fn hello(wire: &mut Wire<'_>, spec: &RunSpec, state: Option<&State>, finished: bool) -> Result<()> {
    let encoding = wire.encoding;
    wire.send(&ServerMsg::Hello {
        protocol: PROTOCOL,
        version: VERSION,
        needs_init: state.is_none(),
        dimension: spec.dimension,
        samples: spec.config.samples,
        iterations: spec.config.iterations,
        iterations_done: state.map_or(0, |s| s.records.len()),
        finished,
        encoding,
    })
}

fn start(
    dir: &Path,
    spec: RunSpec,
    learner: Box<dyn Engine>,
    wire: &mut Wire<'_>,
) -> Result<Outcome> {
    let mut session = Session::open(dir, spec, learner)?;
    let finished = session.learner.is_finished();
    let done = session.learner.iterations_done();
    wire.log(&format!(
        "reprise serve: {} in {}{}",
        session.spec.config,
        dir.display(),
        if finished {
            ", finished".to_string()
        } else if done > 0 {
            format!(", resuming at iteration {done}")
        } else {
            String::new()
        }
    ));
    hello(wire, &session.spec, Some(session.learner.state()), finished)?;
    session.run(wire)
}

/// Serve a run whose initial distribution `init` is known (a skill file, a transfer): `spec.shape`
/// and `spec.dimension = D` must be set. Resumes the checkpoint in `dir` when there is one.
///
/// # Errors
/// A folder of another run, an unreadable or edited checkpoint, an unwritable folder, or a broken
/// output stream. Refused messages are not errors: they are answered and the server goes on.
pub fn serve<const D: usize>(
    dir: &Path,
    spec: RunSpec,
    init: &TransferInit<f64, D>,
    wire: &mut Wire<'_>,
) -> Result<Outcome> {
    ensure!(
        spec.dimension == Some(D) && spec.shape.is_some_and(|s| s.weights() == D),
        "serve: the run's shape does not have {D} weights"
    );
    check_folder(dir, &spec)?;
    let learner = engine::<D>(dir, &spec, Some(init))?;
    start(dir, spec, learner, wire)
}

/// Serve a run whose initial distribution the client sends (`init`), with `spec.source` =
/// `client`. A folder that already holds the run resumes without `init`. An `init` that `check`
/// refuses is answered with `error` and changes nothing.
///
/// # Errors
/// As [`serve`].
pub fn serve_client_init(
    dir: &Path,
    spec: RunSpec,
    wire: &mut Wire<'_>,
    check: InitCheck<'_>,
) -> Result<Outcome> {
    ensure!(
        spec.client_init(),
        "serve: the run's source is not `client`"
    );
    if let Some(old) = check_folder(dir, &spec)?
        && old.dimension.is_some()
        && dir.join("checkpoint.json").exists()
    {
        return start_from_client(dir, old, None, wire)?;
    }
    wire.log(&format!(
        "reprise serve: {} in {}, waiting for the client's init",
        spec.config,
        dir.display()
    ));
    hello(wire, &spec, None, false)?;
    let mut buf = Vec::new();
    loop {
        let Some(line) = wire.read_line(&mut buf)? else {
            return Ok(Outcome::EndOfInput);
        };
        let msg = match line.and_then(|l| {
            if l.trim().is_empty() {
                Ok(None)
            } else {
                parse(&l).map(Some)
            }
        }) {
            Ok(Some(m)) => m,
            Ok(None) => continue,
            Err(e) => {
                refuse(wire, &e, None)?;
                continue;
            }
        };
        match msg {
            ClientMsg::Init(init) => {
                let full = match complete(&spec, &init).and_then(|full| {
                    check(&init).context("init")?;
                    Ok(full)
                }) {
                    Ok(full) => full,
                    Err(e) => {
                        refuse(wire, &e, None)?;
                        continue;
                    }
                };
                match start_from_client(dir, full, Some(&init), wire)? {
                    Ok(o) => return Ok(o),
                    Err(e) => refuse(wire, &e, None)?,
                }
            }
            ClientMsg::Stop => {
                wire.send(&ServerMsg::Stopped { pending: None })?;
                return Ok(Outcome::Stopped);
            }
            ClientMsg::Ask | ClientMsg::Tell { .. } => refuse(
                wire,
                &anyhow!("no initial distribution yet: send init first"),
                None,
            )?,
        }
    }
}

/// The spec completed by the client's `init`, after checking the init's shapes.
fn complete(spec: &RunSpec, init: &InitMsg) -> Result<RunSpec> {
    let d = init.mean.len();
    ensure!(
        (1..=MAX_DIMENSION).contains(&d),
        "init: `mean` has {d} entries; this server takes 1 to {MAX_DIMENSION} weights"
    );
    ensure!(
        init.cov.len() == d,
        "init: `cov` has {} rows, expected {d}",
        init.cov.len()
    );
    for (r, row) in init.cov.iter().enumerate() {
        ensure!(
            row.len() == d,
            "init: `cov[{r}]` has {} entries, expected {d}",
            row.len()
        );
    }
    init.shape.validate(d).context("init")?;
    Ok(RunSpec {
        shape: Some(init.shape),
        dimension: Some(d),
        ..spec.clone()
    })
}

/// The learner for a client's init (or the checkpoint), or why the init is refused.
enum Started {
    /// The learner refuses the init (asymmetric, not positive definite): answer it, wait for another.
    Refused(anyhow::Error),
    /// The learner of the run.
    Engine(Box<dyn Engine>),
}

fn client_engine<const D: usize>(
    dir: &Path,
    spec: &RunSpec,
    init: Option<&InitMsg>,
) -> Result<Started> {
    let Some(init) = init else {
        return engine::<D>(dir, spec, None).map(Started::Engine);
    };
    let typed = TransferInit {
        mean: SVector::<f64, D>::from_iterator(init.mean.iter().copied()),
        cov: SMatrix::<f64, D, D>::from_fn(|r, c| init.cov[r][c]),
    };
    if let Err(e) = Learner::new(&typed, spec.config, "") {
        return Ok(Started::Refused(e.context("init")));
    }
    engine::<D>(dir, spec, Some(&typed)).map(Started::Engine)
}

/// Serve the run of a client's `init` (or resume it, without one).
fn start_from_client(
    dir: &Path,
    spec: RunSpec,
    init: Option<&InitMsg>,
    wire: &mut Wire<'_>,
) -> Result<Result<Outcome, anyhow::Error>> {
    let d = spec.dimension.unwrap_or(0);
    let learner = match dispatch(d, dir, &spec, init)? {
        Started::Engine(l) => l,
        Started::Refused(e) => return Ok(Err(e)),
    };
    let Some(init) = init else {
        return start(dir, spec, learner, wire).map(Ok);
    };
    let mut session = Session::open(dir, spec, learner)?;
    wire.log(&format!(
        "reprise serve: init of {d} weights accepted; {} in {}",
        session.spec.config,
        dir.display()
    ));
    // the reply to init: the pending ask
    match session.handle(ClientMsg::Init(init.clone()), wire) {
        Ok(Next::Finish(o)) => return Ok(Ok(o)),
        Ok(Next::Continue) => {}
        Err(e) => refuse(wire, &e, session.pending())?,
    }
    session.run(wire).map(Ok)
}

/// The learner of `d` weights: one instance of `Learner<D>` per supported `D`.
fn dispatch(d: usize, dir: &Path, spec: &RunSpec, init: Option<&InitMsg>) -> Result<Started> {
    reprise_learn::dimensions!(d, client_engine(dir, spec, init)).unwrap_or_else(|| {
        Err(anyhow!(
            "{d} weights: this server takes 1 to {MAX_DIMENSION}"
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_finite_tokens_are_quoted_outside_strings_only() {
        assert_eq!(
            quote_non_finite(r#"{"a":[NaN,-Infinity,Infinity],"b":"NaN \"Infinity\""}"#),
            r#"{"a":["NaN","-Infinity","Infinity"],"b":"NaN \"Infinity\""}"#
        );
        assert!(matches!(
            quote_non_finite("[1]"),
            std::borrow::Cow::Borrowed(_)
        ));
    }

    #[test]
    fn a_tell_parses_bit_exactly() {
        let x = 0.1f64 + 0.2;
        let line = format!(
            r#"{{"type":"tell","iteration":3,"returns":[{x},-1e-300],"mean_return":-2,"failed":1}}"#
        );
        let ClientMsg::Tell { tell, descriptor } = parse(&line).unwrap() else {
            panic!("not a tell");
        };
        assert_eq!(tell.returns, vec![x, -1e-300]);
        assert_eq!(
            (tell.iteration, tell.mean_return, tell.failed),
            (3, -2.0, 1)
        );
        assert!(descriptor.is_none());
    }

    #[test]
    fn each_malformed_message_is_named() {
        let err = |l: &str| format!("{:#}", parse(l).unwrap_err());
        assert!(err("{").contains("not valid JSON"));
        assert!(err("3").contains("not a JSON object"));
        assert!(err(r#"{"type":7}"#).contains("`type` is not a string"));
        assert!(err(r#"{"type":"tel"}"#).contains("unknown message type \"tel\""));
        assert!(err(r#"{"type":"ask","x":1}"#).contains("unknown field `x`"));
        assert!(err(r#"{"type":"tell","returns":[]}"#).contains("no field `iteration`"));
        assert!(
            err(
                r#"{"type":"tell","iteration":0,"returns":[1],"mean_return":0,"descriptor":[[0]]}"#
            )
            .contains("`descriptor[0]` is not a point")
        );
        assert!(
            err(r#"{"type":"init","mean":[0],"cov":[[Infinity]],"joints":1,"basis_per_joint":2,"duration_s":1}"#)
                .contains("`cov[0][0]` is inf")
        );
    }
}
