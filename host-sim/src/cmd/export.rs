//! `reprise export`: write a skill's mean movement as the firmware's binary blob.
//!
//! ```text
//! reprise export --skill SKILL.json --out skill.bin [--velocity-limit RAD_PER_S]
//! reprise export --dataset A --task 1 --out skill.bin      (a library skill, built on the fly)
//! ```
//!
//! The blob ([`reprise_core::blob`], 128 bytes for 3 joints x 6 basis functions) holds the basis
//! width, the control tick ([`crate::TICK_S`]) and tick count, the arm's joint limits (the robot profile's,
//! [`reprise_core::PLANAR_PUSHER`], equal to [`crate::sim::scene::JOINT_LIMITS`]), a velocity limit per
//! joint and the mean weights rounded to `f32`. It is written atomically (temporary file in the
//! destination folder, then rename).
//!
//! A skill is exported only if the firmware would accept it: the blob is checked against the robot
//! profile exactly as the firmware checks it at load ([`reprise_core::Replay::new`]), so a skill
//! whose mean trajectory leaves a joint's range (beyond the profile's tolerance) or exceeds its max
//! speed, or a `--velocity-limit` above the robot's max speed, is refused with a message naming the
//! joint, the time and the value; so is a `--velocity-limit` that is not finite and positive, or
//! below the skill's peak joint speed (the controller would slow the movement down and reshape it).

use crate::io::skill_file::SkillFile;
use crate::sim::dataset::{self, Dataset};
use anyhow::{Context, Result};
use std::path::PathBuf;

pub use crate::io::blob::{DEFAULT_VELOCITY_LIMIT, HostBlob, blob_of, encode};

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
    /// Velocity limit of every joint (rad/s), at most the robot's max speed (3 rad/s) and at least
    /// the skill's peak joint speed.
    #[arg(long, default_value_t = DEFAULT_VELOCITY_LIMIT, allow_negative_numbers = true)]
    pub velocity_limit: f64,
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
            crate::io::refuse_output_is_input("--out", &args.out, &[path])?;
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
    say!(
        "wrote {} ({} bytes) from {source}",
        args.out.display(),
        bytes.len()
    )?;
    Ok(())
}
