//! The protocol's messages: what the server sends ([`ServerMsg`]), what a client sends
//! ([`ClientMsg`], [`InitMsg`]), the checks a server applies to an `init`, and how a run ends.
//!
//! **May use:** [`reprise_files::io::skill_file`] (a skill's provenance), `serde`.

use anyhow::Result;
use reprise_files::io::skill_shapes::Shape;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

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

/// Messages of the server.
#[derive(Debug, Serialize)]
#[serde(tag = "type", rename_all = "lowercase")]
pub(super) enum ServerMsg<'a> {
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

/// What the caller of [`serve_client_init`](super::serve_client_init) requires of a client's `init` beyond its shapes (the
/// robot's profile, the learner's bounds), checked before it is accepted: `Err` is sent to the
/// client as the refusal.
pub type InitCheck<'a> = &'a dyn Fn(&InitMsg) -> Result<()>;

/// What a final tell's descriptor must satisfy ([`Wire::check_descriptor`](super::Wire::check_descriptor)): `Err` is sent to the
/// client as the refusal.
pub type DescriptorCheck<'a> = &'a dyn Fn(&[[f64; 2]]) -> Result<()>;

/// Messages of the client.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum ClientMsg {
    Init(InitMsg),
    Ask,
    Tell {
        tell: TellMsg,
        descriptor: Option<Vec<[f64; 2]>>,
    },
    Stop,
}

/// A `tell` as the wire has it: one shape for every ask, so the final tell too carries the
/// iteration of its ask (the number of iterations told), `returns` (none) and `failed` (of its one
/// evaluation). The session reads it as the learner's `Tell` of the pending ask's variant.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct TellMsg {
    pub(super) iteration: usize,
    pub(super) returns: Vec<f64>,
    pub(super) mean_return: f64,
    pub(super) failed: usize,
}

/// Vectors of an `ask`: numbers, or one base64 string.
#[derive(Debug, Serialize)]
#[serde(untagged)]
pub(super) enum Vectors<'a> {
    Numbers(Vec<&'a [f64]>),
    One(&'a [f64]),
    Base64(String),
}

/// The `timing` field of `done`: this server process's wall time since it started, split.
#[derive(Debug, Serialize)]
pub(super) struct TimingMsg {
    pub(super) evaluations: usize,
    pub(super) total_s: f64,
    pub(super) learner_s: f64,
    pub(super) files_s: f64,
    /// Everything else: reading, parsing and writing messages, and waiting for the client.
    pub(super) protocol_s: f64,
}

/// How vectors travel in `ask` messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Encoding {
    /// JSON arrays of numbers (read back bit-exactly).
    #[default]
    Numbers,
    /// Base64 of the little-endian f64 bytes, samples row by row ([`reprise_files::io::base64`]): about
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
