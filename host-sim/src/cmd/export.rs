//! `reprise export`: write a skill's mean movement as the firmware's binary blob.
//!
//! ```text
//! reprise export --skill SKILL.json --out skill.bin [--velocity-limit RAD_PER_S]
//! reprise export --dataset A --task 1 --out skill.bin      (a library skill, built on the fly)
//! reprise export --robot ROBOT.toml --skill SKILL.json --out skill.bin   (any robot's shape)
//! ```
//!
//! With `--robot` (a robot file, `host-sim/robots/*.toml`, [`reprise_robot::Robot`]) the blob is
//! the robot's: its shape, tick and limits, the velocity limit of each joint its max speed unless
//! `--velocity-limit` gives one for all. A skill whose joints, basis functions per joint or basis
//! width differ from the robot's is refused naming both values; so is a movement that is not a
//! whole number of the robot's ticks or longer than its longest movement, or beyond its limits.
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
use crate::io::skill_shapes;
use crate::sim::dataset::{self, Dataset};
use anyhow::{Context, Result};
use reprise_robot::Robot;
use std::path::{Path, PathBuf};

pub use crate::io::blob::{DEFAULT_VELOCITY_LIMIT, HostBlob, blob_for, blob_of, encode};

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
    /// Velocity limit of every joint (rad/s), at most the robot's max speed and at least the
    /// skill's peak joint speed (default: the max speed, 3 rad/s for the pusher; each joint's own
    /// with --robot).
    #[arg(long, allow_negative_numbers = true)]
    pub velocity_limit: Option<f64>,
    /// The robot file whose shape, tick and limits the blob takes (default: the planar pusher).
    #[arg(long, requires = "skill")]
    pub robot: Option<PathBuf>,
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

/// The blob of the skill file `skill` for the robot file `robot` (see the module docs).
///
/// # Errors
/// An unreadable robot or skill file, a shape this program does not export (1-8 joints, 4-16 basis
/// functions), a skill whose shape or basis width differs from the robot's (naming both), or a
/// movement the robot's profile refuses.
pub fn robot_blob(robot: &Path, skill: &Path, velocity_limit: Option<f64>) -> Result<Vec<u8>> {
    let r = Robot::read(robot)?;
    let file = skill_shapes::read(skill)?;
    file_blob(&r, robot, &file, skill, velocity_limit)
}

/// [`robot_blob`] of a robot and a skill file already read (`robot` and `skill` name them).
///
/// # Errors
/// As [`robot_blob`], but for reading the files.
pub fn file_blob(
    r: &Robot,
    robot: &Path,
    file: &SkillFile,
    skill: &Path,
    velocity_limit: Option<f64>,
) -> Result<Vec<u8>> {
    let name = robot.display().to_string();
    let (j, b) = (r.joints.len(), r.skill.basis_per_joint);
    use reprise_robot::ShapeDifference as S;
    let basis = file.basis_per_joint as usize;
    if let Some(d) = r.shape_difference(file.joints as usize, basis, file.basis_width) {
        let (ours, theirs) = match d {
            S::Joints { skill, robot } => (format!("{skill} joints"), robot.to_string()),
            S::Basis { skill, robot } => (
                format!("{skill} basis functions per joint"),
                robot.to_string(),
            ),
            S::Width { skill, robot } => (format!("the basis width {skill}"), robot.to_string()),
        };
        anyhow::bail!(
            "skill file {} has {ours}; robot file {name} ({}) has {theirs}",
            skill.display(),
            r.name
        );
    }
    reprise_robot::by_shape!(weights: j, b, robot_shape_blob(r, &name, file, velocity_limit))
        .with_context(|| {
            format!(
                "robot file {name}: {j} joints x {b} basis functions is not a shape `reprise \
                 export` writes (1-8 joints, 4-16 basis functions)"
            )
        })?
        .with_context(|| format!("exporting {} for robot file {name}", skill.display()))
}

fn robot_shape_blob<const J: usize, const B: usize, const D: usize>(
    robot: &Robot,
    name: &str,
    file: &SkillFile,
    velocity_limit: Option<f64>,
) -> Result<Vec<u8>> {
    let profile = robot.profile::<J>(name)?.to_f32();
    let promp = skill_shapes::to_promp::<J, B, D>(file)?;
    let limits = match velocity_limit {
        Some(v) => [v; J],
        None => profile.max_speed.map(f64::from),
    };
    Ok(encode(&blob_for(&promp, &profile, limits)?))
}

/// Run `reprise export`.
///
/// # Errors
/// When the skill cannot be loaded or exported, or the blob cannot be written.
pub fn run(args: Args) -> Result<()> {
    let limit = args.velocity_limit.unwrap_or(DEFAULT_VELOCITY_LIMIT);
    let (bytes, source) = match (&args.skill, args.dataset, args.task) {
        (Some(path), _, _) => {
            crate::io::refuse_output_is_input("--out", &args.out, &[path])?;
            match &args.robot {
                None => {
                    let (_, skill) = SkillFile::load(path)?;
                    let blob = blob_of(&skill.promp, limit)
                        .with_context(|| format!("exporting {}", path.display()))?;
                    (encode(&blob), path.display().to_string())
                }
                Some(robot) => (
                    robot_blob(robot, path, args.velocity_limit)?,
                    path.display().to_string(),
                ),
            }
        }
        (None, Some(d), Some(t)) => (library_blob(d, t, limit)?, format!("dataset {d} task {t}")),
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
