//! `reprise replay`: evaluate a skill blob on the host with the firmware's code
//! ([`reprise_core::Replay`], `f32`) under the firmware's robot profile
//! ([`reprise_core::PLANAR_PUSHER`]), and print the digest of its setpoint stream.
//!
//! ```text
//! reprise replay --blob skill.bin [--robot ROBOT.toml] [--digest] [--every N] [--csv FILE]
//! ```
//!
//! `--robot` names a robot file (`host-sim/robots/*.toml`, [`reprise_robot::Robot`]) whose profile
//! the blob is checked against and replayed under, for any shape of 1-8 joints and 4-16 basis
//! functions; without it, the planar pusher's compiled-in profile. `--csv FILE` writes every
//! setpoint the controller commands (the start posture at `t = 0`, then each tick of the
//! movement at the end of its tick: time, then position and velocity per joint) and beside it the
//! pictures `STEM-position.svg` and `STEM-velocity.svg`.
//!
//! The last line is always `digest: <16 hex digits>`: FNV-1a (64 bit) over the bit patterns of every
//! limited setpoint of the movement, tick by tick ([`reprise_core::Fnv1a64`]). The firmware prints the
//! same line for the same blob: x86-64 and the Cortex-M4F compute the same bits. With `--digest`
//! nothing else is printed; otherwise every N-th setpoint and a summary come first.
//!
//! A blob is refused, as by the firmware, when it does not decode (its `BlobError`, codes 1-9) or
//! exceeds the robot profile (its `ProfileError`, codes 11-16), with the code in the message.

use crate::plot::{self, Series};
use crate::{BASIS, JOINTS};
use anyhow::{Context, Result, anyhow, bail};
use reprise_core::{Fnv1a64, PLANAR_PUSHER_F32, Replay, Setpoint, SetpointSink, blob};
use reprise_robot::Robot;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Arguments of `reprise replay`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The blob file (from `reprise export`).
    #[arg(long)]
    pub blob: PathBuf,
    /// Print only the digest line.
    #[arg(long)]
    pub digest: bool,
    /// Print every N-th setpoint (without --digest).
    #[arg(long, default_value_t = 250)]
    pub every: u32,
    /// The robot file whose profile the blob is checked against and replayed under (default: the
    /// planar pusher's compiled-in profile).
    #[arg(long)]
    pub robot: Option<PathBuf>,
    /// Write every setpoint to this CSV file (t, positions, velocities), and its pictures beside it.
    #[arg(long)]
    pub csv: Option<PathBuf>,
}

/// Read and verify a blob file: decoded, then checked against the robot profile.
///
/// # Errors
/// When the file cannot be read, the blob is rejected or it exceeds the robot profile (the error and
/// its code, naming the file).
pub fn load(path: &Path) -> Result<(blob::SkillBlob<JOINTS, BASIS>, Replay<JOINTS, BASIS>)> {
    // A regular file longer than a blob of this shape is refused as the firmware refuses it, by
    // its length, without being read; anything else (a FIFO, a device) is refused unread by the
    // bounded reader.
    let expected = blob::encoded_len(JOINTS, BASIS);
    if let Some(len) = std::fs::metadata(path)
        .ok()
        .filter(|m| m.is_file())
        .map(|m| m.len())
        .filter(|&len| len > expected as u64)
    {
        let e = blob::BlobError::Oversized {
            len: usize::try_from(len).unwrap_or(usize::MAX),
            expected,
        };
        anyhow::bail!(
            "blob {} rejected: oversized blob: {len} bytes, expected {expected} (error code {})",
            path.display(),
            e.code()
        );
    }
    let bytes = crate::io::read_capped_bytes(path, expected as u64, "blob")?;
    let skill = blob::decode::<JOINTS, BASIS>(&bytes).map_err(|e| {
        anyhow!(
            "blob {} rejected: {e} (error code {})",
            path.display(),
            e.code()
        )
    })?;
    let replay = Replay::new(&skill, &PLANAR_PUSHER_F32).map_err(|e| {
        anyhow!(
            "blob {} refused by the robot profile: {e} (error code {})",
            path.display(),
            e.code()
        )
    })?;
    Ok((skill, replay))
}

/// Run `reprise replay`.
///
/// # Errors
/// As [`load`], or for `--robot`: a robot file that does not read, a shape this program does not
/// replay, a blob of another shape or beyond the robot's profile; an unwritable `--csv`.
pub fn run(args: Args) -> Result<()> {
    match &args.robot {
        None => {
            let (skill, replay) = load(&args.blob)?;
            stream(&skill, replay, "planar-pusher", &args)
        }
        Some(path) => {
            let robot = Robot::read(path)?;
            let (j, b) = (robot.joints.len(), robot.skill.basis_per_joint);
            let name = path.display().to_string();
            reprise_robot::by_shape!(j, b, replay_robot(&robot, &name, &args)).with_context(
                || {
                    format!(
                        "robot file {name}: {j} joints x {b} basis functions is not a shape \
                         `reprise replay` runs (1-8 joints, 4-16 basis functions)"
                    )
                },
            )?
        }
    }
}

/// The largest blob of any shape (8 joints x 16 basis functions: 628 bytes).
const MAX_BLOB_BYTES: u64 =
    blob::encoded_len(reprise_robot::MAX_JOINTS, reprise_robot::MAX_BASIS) as u64;

/// Read a blob of `J` x `B`, check it against the robot's profile and replay it.
fn replay_robot<const J: usize, const B: usize>(
    robot: &Robot,
    file: &str,
    args: &Args,
) -> Result<()> {
    let profile = robot.profile::<J>(file)?.to_f32();
    let path = &args.blob;
    let bytes = crate::io::read_capped_bytes(path, MAX_BLOB_BYTES, "blob")?;
    let skill = blob::decode::<J, B>(&bytes).map_err(|e| match e {
        blob::BlobError::ShapeMismatch { joints, basis, .. } => anyhow!(
            "blob {} is {joints} joints x {basis} basis functions; robot file {file} ({}) is {J} \
             x {B} (error code {})",
            path.display(),
            robot.name,
            e.code()
        ),
        _ => anyhow!(
            "blob {} rejected: {e} (error code {})",
            path.display(),
            e.code()
        ),
    })?;
    let replay = Replay::new(&skill, &profile).map_err(|e| {
        anyhow!(
            "blob {} refused by the profile of robot file {file} ({}): {e} (error code {})",
            path.display(),
            robot.name,
            e.code()
        )
    })?;
    stream(&skill, replay, &robot.name, args)
}

/// Replay every tick: print (`--every`, the summary, the digest) and write `--csv`.
fn stream<const J: usize, const B: usize>(
    skill: &blob::SkillBlob<J, B>,
    mut replay: Replay<J, B>,
    robot: &str,
    args: &Args,
) -> Result<()> {
    let mut digest = Fnv1a64::new();
    let mut peak_speed = [0.0f32; J];
    let start = replay.hold();
    let mut last = start.position;
    let mut rows: Vec<Setpoint<J>> = vec![start];
    let mut n = 0u32;
    while let Some(sp) = replay.tick() {
        digest.setpoint(&sp);
        n += 1;
        last = sp.position;
        for (peak, v) in peak_speed.iter_mut().zip(&sp.velocity) {
            *peak = peak.max(v.abs());
        }
        if args.csv.is_some() {
            rows.push(sp);
        }
        if !args.digest && args.every > 0 && n.is_multiple_of(args.every) {
            say!(
                "tick {n}: q = {:.5?} rad, qd = {:.5?} rad/s",
                sp.position,
                sp.velocity
            )?;
        }
    }
    if let Some(csv) = &args.csv {
        write_setpoints(csv, robot, skill.tick_us(), &rows)?;
    }
    if !args.digest {
        say!(
            "ticks: {n} of {} us, final position {last:.5?} rad, peak speeds {peak_speed:.3?} rad/s",
            skill.tick_us(),
        )?;
    }
    say!("digest: {:016x}", digest.digest())?;
    Ok(())
}

/// The setpoints as CSV (`t_s,q1..qJ,qd1..qdJ`; the start posture at 0, tick `k` at `(k + 1) dt`)
/// and their pictures, `STEM-position.svg` and `STEM-velocity.svg` beside the CSV.
fn write_setpoints<const J: usize>(
    csv: &Path,
    robot: &str,
    tick_us: u16,
    rows: &[Setpoint<J>],
) -> Result<()> {
    let mut text = String::from("t_s");
    for j in 1..=J {
        let _ = write!(text, ",q{j}");
    }
    for j in 1..=J {
        let _ = write!(text, ",qd{j}");
    }
    text.push('\n');
    // whole microseconds, then seconds: no rounding drift over the ticks
    let time = |i: usize| (i as f64 * f64::from(tick_us)) / 1e6;
    for (i, sp) in rows.iter().enumerate() {
        let _ = write!(text, "{}", time(i));
        for x in sp.position.iter().chain(&sp.velocity) {
            let _ = write!(text, ",{x}");
        }
        text.push('\n');
    }
    let stem = csv
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "setpoints".into());
    let dir = csv.parent().unwrap_or(Path::new(""));
    let pictures = [
        ("position", "position (rad)"),
        ("velocity", "velocity (rad/s)"),
    ]
    .map(|(what, unit)| (dir.join(format!("{stem}-{what}.svg")), what, unit));
    if pictures.iter().any(|(p, _, _)| p == csv) {
        bail!(
            "--csv {} would be overwritten by its own picture",
            csv.display()
        );
    }
    crate::io::atomic::write(csv, text.as_bytes())?;
    let x: Vec<f64> = (0..rows.len()).map(time).collect();
    for (path, what, unit) in &pictures {
        let series: Vec<Series> = (0..J)
            .map(|j| Series {
                label: format!("joint {}", j + 1),
                color: plot::PALETTE[j % plot::PALETTE.len()],
                x: x.clone(),
                mean: rows
                    .iter()
                    .map(|sp| {
                        f64::from(if *what == "position" {
                            sp.position[j]
                        } else {
                            sp.velocity[j]
                        })
                    })
                    .collect(),
                std: None,
                dashed: false,
            })
            .collect();
        let svg = plot::line_chart_svg(
            &format!("{robot}: commanded {what} per joint"),
            "time (s)",
            unit,
            &series,
            (900, 500),
        )?;
        crate::io::atomic::write(path, svg.as_bytes())?;
    }
    Ok(())
}
