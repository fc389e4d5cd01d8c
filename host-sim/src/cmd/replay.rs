//! `reprise replay`: evaluate a skill blob on the host with the firmware's code
//! ([`reprise_core::Replay`], `f32`) under the firmware's robot profile
//! ([`reprise_core::PLANAR_PUSHER`]), and print the digest of its setpoint stream.
//!
//! ```text
//! reprise replay --blob skill.bin [--digest] [--every N]
//! ```
//!
//! The last line is always `digest: <16 hex digits>`: FNV-1a (64 bit) over the bit patterns of every
//! limited setpoint of the movement, tick by tick ([`reprise_core::Fnv1a64`]). The firmware prints the
//! same line for the same blob: x86-64 and the Cortex-M4F compute the same bits. With `--digest`
//! nothing else is printed; otherwise every N-th setpoint and a summary come first.
//!
//! A blob is refused, as by the firmware, when it does not decode (its `BlobError`, codes 1-9) or
//! exceeds the robot profile (its `ProfileError`, codes 11-16), with the code in the message.

use crate::{BASIS, JOINTS};
use anyhow::{Result, anyhow};
use reprise_core::{Fnv1a64, PLANAR_PUSHER_F32, Replay, SetpointSink, blob};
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
    let replay = Replay::checked(&skill, &PLANAR_PUSHER_F32).map_err(|e| {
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
/// As [`load`].
pub fn run(args: Args) -> Result<()> {
    let (skill, mut replay) = load(&args.blob)?;
    let mut digest = Fnv1a64::new();
    let mut peak_speed = [0.0f32; JOINTS];
    let mut last = replay.hold().position;
    let mut n = 0u32;
    while let Some(sp) = replay.tick() {
        digest.setpoint(&sp);
        n += 1;
        last = sp.position;
        for (peak, v) in peak_speed.iter_mut().zip(&sp.velocity) {
            *peak = peak.max(v.abs());
        }
        if !args.digest && args.every > 0 && n.is_multiple_of(args.every) {
            say!(
                "tick {n}: q = {:.5?} rad, qd = {:.5?} rad/s",
                sp.position,
                sp.velocity
            )?;
        }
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
