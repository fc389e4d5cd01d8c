//! `reprise export`: write a skill's mean movement as the firmware's binary blob.
//!
//! ```text
//! reprise export --skill SKILL.json --out skill.bin [--velocity-limit RAD_PER_S]
//! reprise export --dataset A --task 1 --out skill.bin      (a library skill, built on the fly)
//! ```
//!
//! The blob ([`reprise_core::blob`], 128 bytes for 3 joints x 6 basis functions) holds the basis
//! width, the control tick ([`TICK_S`]) and tick count, the arm's joint limits (the robot profile's,
//! [`reprise_core::PLANAR_PUSHER`], equal to [`crate::sim::scene::JOINT_LIMITS`]), a velocity limit per
//! joint and the mean weights rounded to `f32`. It is written atomically (temporary file in the
//! destination folder, then rename).
//!
//! A skill is exported only if the firmware would accept it: the blob is checked against the robot
//! profile exactly as the firmware checks it at load ([`reprise_core::Replay::checked`]), so a skill
//! whose mean trajectory leaves a joint's range (beyond the profile's tolerance) or exceeds its max
//! speed, or a `--velocity-limit` above the robot's max speed, is refused with a message naming the
//! joint, the time and the value.

use crate::io::skill_file::SkillFile;
use crate::sim::dataset::{self, Dataset};
use crate::{BASIS, HostProMp, JOINTS, TICK_S};
use anyhow::{Context, Result, anyhow, ensure};
use reprise_core::blob::{SkillBlob, encoded_len};
use reprise_core::{PLANAR_PUSHER_F32, Replay};
use std::path::PathBuf;

/// Default velocity limit (rad/s) of every joint: the robot profile's max speed, about twice the
/// library's and learned skills' peak joint speeds (1.45 rad/s).
pub const DEFAULT_VELOCITY_LIMIT: f64 = 3.0;

/// The firmware's blob type: [`JOINTS`] x [`BASIS`].
pub type HostBlob = SkillBlob<JOINTS, BASIS>;

/// Arguments of `reprise export`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The skill JSON file to export (a learned skill or a library skill).
    #[arg(long, conflicts_with_all = ["dataset", "task"], required_unless_present = "dataset")]
    pub skill: Option<PathBuf>,
    /// Export a library skill of this dataset instead (with --task).
    #[arg(long, requires = "task")]
    pub dataset: Option<Dataset>,
    /// The library task, 1-10 (with --dataset).
    #[arg(long, requires = "dataset")]
    pub task: Option<usize>,
    /// The blob file to write.
    #[arg(long)]
    pub out: PathBuf,
    /// Velocity limit of every joint (rad/s), at most the robot's max speed (3 rad/s).
    #[arg(long, default_value_t = DEFAULT_VELOCITY_LIMIT)]
    pub velocity_limit: f64,
}

/// The blob of a ProMP's mean: the robot profile's joint limits, `velocity_limit` (rad/s) for every
/// joint, the control tick [`TICK_S`]; checked against the robot profile as the firmware checks it.
///
/// # Errors
/// When the ProMP's duration is not a whole number of ticks (at most 65535), a value does not fit
/// the blob (non-finite, out of range), or the blob exceeds the robot profile (naming the joint, the
/// time and the value).
pub fn blob_of(promp: &HostProMp, velocity_limit: f64) -> Result<HostBlob> {
    let basis = promp.basis();
    let ticks = basis.duration() / TICK_S;
    ensure!(
        (ticks - ticks.round()).abs() < 1e-9 && (1.0..=65535.0).contains(&ticks.round()),
        "the movement lasts {} s, not a whole number (1-65535) of {TICK_S} s ticks",
        basis.duration()
    );
    let mut weights = [[0.0f32; BASIS]; JOINTS];
    for (j, row) in weights.iter_mut().enumerate() {
        for (b, w) in row.iter_mut().enumerate() {
            *w = promp.mean()[j * BASIS + b] as f32;
        }
    }
    let blob = SkillBlob::new(
        basis.width() as f32,
        (TICK_S * 1e6).round() as u16,
        ticks.round() as u16,
        PLANAR_PUSHER_F32.position_limits,
        [velocity_limit as f32; JOINTS],
        weights,
    )
    .map_err(|e| anyhow!("the skill does not fit the firmware blob: {e}"))?;
    Replay::checked(&blob, &PLANAR_PUSHER_F32).map_err(|e| {
        anyhow!(
            "the skill exceeds the robot profile (error code {}): {e}",
            e.code()
        )
    })?;
    Ok(blob)
}

/// The bytes of `blob`.
pub fn encode(blob: &HostBlob) -> Vec<u8> {
    let mut bytes = vec![0u8; encoded_len(JOINTS, BASIS)];
    // The buffer has exactly the blob's length, so encoding cannot fail.
    let n = blob.encode(&mut bytes).unwrap_or(0);
    bytes.truncate(n);
    bytes
}

/// The blob bytes of library task `task` of `dataset` with the default velocity limit (what the
/// firmware example embeds for dataset A, task 1).
///
/// # Errors
/// When the library cannot be built or the task does not exist.
pub fn library_blob(dataset: Dataset, task: usize, velocity_limit: f64) -> Result<Vec<u8>> {
    let library = dataset::library_ref(dataset)?;
    let skill = task
        .checked_sub(1)
        .and_then(|i| library.get(i))
        .with_context(|| format!("dataset {dataset} has no task {task} (1-{})", library.len()))?;
    Ok(encode(&blob_of(&skill.promp, velocity_limit)?))
}

/// Run `reprise export`.
///
/// # Errors
/// When the skill cannot be loaded or exported, or the blob cannot be written.
pub fn run(args: Args) -> Result<()> {
    let (bytes, source) = match (&args.skill, args.dataset, args.task) {
        (Some(path), _, _) => {
            let (_, skill) = SkillFile::load(path)?;
            let blob = blob_of(&skill.promp, args.velocity_limit)
                .with_context(|| format!("exporting {}", path.display()))?;
            (encode(&blob), path.display().to_string())
        }
        (None, Some(d), Some(t)) => (
            library_blob(d, t, args.velocity_limit)?,
            format!("dataset {d} task {t}"),
        ),
        _ => anyhow::bail!("give --skill FILE, or --dataset D --task N"),
    };
    crate::io::atomic::write(&args.out, &bytes)?;
    println!(
        "wrote {} ({} bytes) from {source}",
        args.out.display(),
        bytes.len()
    );
    Ok(())
}
