//! A served run's folder: [`RunSpec`] (`DIR/serve.json`, what the run is) and the check that a
//! restart agrees with it.
//!
//! **May use:** `reprise_files::io`, `reprise_learn` (the learner's settings).

use anyhow::{Context, Result, ensure};
use reprise_files::io::skill_file::Provenance;
use reprise_files::io::skill_shapes::Shape;
use reprise_learn::learner::Config;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// What a served run is: `DIR/serve.json`. A restart must agree with it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Always [`PROTOCOL`](super::PROTOCOL).
    pub protocol: String,
    /// Always [`VERSION`](super::VERSION).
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
    /// The robot file whose shape and limits the run's skill has (`reprise serve --robot`): its
    /// name and the FNV-1a 64 checksum of its bytes, so that a restart with another or an edited
    /// robot file is refused; `None` for the pusher.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<String>,
}

impl RunSpec {
    /// The initial distribution comes from the client.
    pub fn client_init(&self) -> bool {
        self.source == "client"
    }

    pub(super) fn fingerprint(&self) -> Result<String> {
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
    let text = reprise_files::io::read_capped(&p, MAX_SPEC_BYTES, "run description")?;
    serde_json::from_str(&text)
        .map(Some)
        .with_context(|| format!("{} is malformed", p.display()))
}

pub(super) fn write_spec(dir: &Path, spec: &RunSpec) -> Result<()> {
    let mut text = serde_json::to_string_pretty(spec).context("cannot serialise serve.json")?;
    text.push('\n');
    let p = spec_path(dir);
    if reprise_files::io::read_capped(&p, MAX_SPEC_BYTES, "run description")
        .is_ok_and(|old| old == text)
    {
        return Ok(());
    }
    reprise_files::io::atomic::write(&p, text.as_bytes())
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
        ("robot file", a.robot != b.robot),
    ]
    .into_iter()
    .filter(|(_, differs)| *differs)
    .map(|(name, _)| name)
    .collect()
}

/// Refuse a folder that holds another run than `spec` describes.
pub(super) fn check_folder(dir: &Path, spec: &RunSpec) -> Result<Option<RunSpec>> {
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
