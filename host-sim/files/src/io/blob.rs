//! The firmware blob of a skill's mean movement ([`reprise_core::blob`], 128 bytes for 3 joints x 6
//! basis functions), built and checked against the robot profile exactly as the firmware checks it
//! at load ([`reprise_core::Replay::new`]). `reprise export` writes it; the checks of skill
//! files (`sim::plausible`) use the same check, so a skill the firmware would refuse is refused
//! when it is read, not only when it is exported.
//!
//! **May use:** `reprise_core` and the crate's shapes.

use crate::{BASIS, HostProMp, HostWeights, JOINTS, TICK_S};
use anyhow::{Result, anyhow, ensure};
use reprise_core::blob::{SkillBlob, encoded_len};
use reprise_core::{PLANAR_PUSHER_F32, Replay};

/// Default velocity limit (rad/s) of every joint: the robot profile's max speed, about twice the
/// library's and learned skills' peak joint speeds (1.45 rad/s).
pub const DEFAULT_VELOCITY_LIMIT: f64 = 3.0;

/// The firmware's blob type: [`JOINTS`] x [`BASIS`].
pub type HostBlob = SkillBlob<JOINTS, BASIS>;

/// The weights of a blob: the pusher's weight vector `w` (joint-major, `w[j * BASIS + b]`) as the
/// firmware's `f32` rows, one per joint. The one conversion of `export`, the plausibility check and
/// the rollouts' controller.
pub fn blob_weights(w: &HostWeights) -> [[f32; BASIS]; JOINTS] {
    let mut weights = [[0.0f32; BASIS]; JOINTS];
    for (j, row) in weights.iter_mut().enumerate() {
        for (b, x) in row.iter_mut().enumerate() {
            *x = w[j * BASIS + b] as f32;
        }
    }
    weights
}

/// The blob of a ProMP's mean: the robot profile's joint limits, `velocity_limit` (rad/s) for every
/// joint, the control tick [`TICK_S`]; checked against the robot profile as the firmware checks it.
///
/// # Errors
/// When the ProMP's duration is not a whole number of ticks (at most 65535), the velocity limit is
/// not finite and positive, a value does not fit the blob (non-finite, out of range), the blob
/// exceeds the robot profile (naming the joint, the time and the value), or the velocity limit is
/// below the mean movement's peak joint speed (the controller would slow the movement down and
/// reshape it: the blob would not replay the skill; naming the joint and the time).
pub fn blob_of(promp: &HostProMp, velocity_limit: f64) -> Result<HostBlob> {
    ensure!(
        velocity_limit.is_finite() && velocity_limit > 0.0,
        "the velocity limit must be finite and positive (rad/s), got {velocity_limit}"
    );
    let basis = promp.basis();
    let ticks = basis.duration() / TICK_S;
    ensure!(
        (ticks - ticks.round()).abs() < 1e-9 && (1.0..=65535.0).contains(&ticks.round()),
        "the movement lasts {} s, not a whole number (1-65535) of {TICK_S} s ticks",
        crate::io::short(basis.duration())
    );
    let weights = blob_weights(promp.mean());
    let blob = SkillBlob::new(
        basis.width() as f32,
        (TICK_S * 1e6).round() as u16,
        ticks.round() as u16,
        PLANAR_PUSHER_F32.position_limits,
        [velocity_limit as f32; JOINTS],
        weights,
    )
    .map_err(|e| anyhow!("the skill does not fit the firmware blob: {e}"))?;
    Replay::new(&blob, &PLANAR_PUSHER_F32).map_err(|e| {
        anyhow!(
            "the skill exceeds the robot profile (error code {}): {e}",
            e.code()
        )
    })?;
    // The mean's peak joint speed, over the ticks the firmware replays (unclamped).
    let mut pass = Replay::new_unchecked(&blob, &PLANAR_PUSHER_F32);
    let (mut peak, mut at) = (0.0f32, (0, 0u16));
    let mut n = 0u16;
    while let Some(sp) = pass.tick_unclamped() {
        n += 1;
        for (j, v) in sp.velocity.iter().enumerate() {
            if v.abs() > peak {
                (peak, at) = (v.abs(), (j, n));
            }
        }
    }
    ensure!(
        peak <= velocity_limit as f32,
        "the velocity limit {velocity_limit} rad/s is below the skill's peak joint speed {peak:.3} \
         rad/s (joint {} at t = {:.3} s): the controller would slow the movement down and reshape \
         it; give at least {peak:.3}",
        at.0,
        f64::from(at.1) * TICK_S
    );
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
