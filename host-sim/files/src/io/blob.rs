//! The firmware blob of a skill's mean movement ([`reprise_core::blob`], 128 bytes for 3 joints x 6
//! basis functions), built and checked against the robot profile exactly as the firmware checks it
//! at load ([`reprise_core::Replay::new`]). `reprise export` writes it; the checks of skill
//! files (`sim::plausible`) use the same check, so a skill the firmware would refuse is refused
//! when it is read, not only when it is exported.
//!
//! **May use:** `reprise_core` and the crate's shapes.

use crate::{BASIS, HostProMp, JOINTS, TICK_S};
use anyhow::{Result, anyhow, ensure};
use nalgebra::SVector;
use reprise_core::blob::{SkillBlob, encoded_len};
use reprise_core::{PLANAR_PUSHER_F32, ProMp, Replay, RobotProfile};

/// Default velocity limit (rad/s) of every joint: the robot profile's max speed, about twice the
/// library's and learned skills' peak joint speeds (1.45 rad/s).
pub const DEFAULT_VELOCITY_LIMIT: f64 = 3.0;

/// The firmware's blob type: [`JOINTS`] x [`BASIS`].
pub type HostBlob = SkillBlob<JOINTS, BASIS>;

/// The weights of a blob: a weight vector `w` (joint-major, `w[j * B + b]`) as the firmware's
/// `f32` rows, one per joint. The one conversion of `export`, the plausibility check and the
/// rollouts' controller.
pub fn blob_weights<const J: usize, const B: usize, const D: usize>(
    w: &SVector<f64, D>,
) -> [[f32; B]; J] {
    let mut weights = [[0.0f32; B]; J];
    for (j, row) in weights.iter_mut().enumerate() {
        for (b, x) in row.iter_mut().enumerate() {
            *x = w[j * B + b] as f32;
        }
    }
    weights
}

/// The blob of a ProMP's mean: the robot profile's joint limits, `velocity_limit` (rad/s) for every
/// joint, the control tick [`TICK_S`]; checked against the robot profile as the firmware checks it
/// ([`blob_for`] with the pusher's profile).
///
/// # Errors
/// As [`blob_for`].
pub fn blob_of(promp: &HostProMp, velocity_limit: f64) -> Result<HostBlob> {
    debug_assert_eq!(f64::from(PLANAR_PUSHER_F32.tick_us) / 1e6, TICK_S);
    blob_for(promp, &PLANAR_PUSHER_F32, [velocity_limit; JOINTS])
}

/// The number of ticks of `tick_us` microseconds a movement of `duration_s` seconds lasts, as a blob
/// holds it: a whole number (to 1e-9 of a tick) from 1 to 65535.
///
/// # Errors
/// A duration that is not such a number of ticks.
pub fn ticks_of(duration_s: f64, tick_us: u16) -> Result<u16> {
    let tick_s = f64::from(tick_us) / 1e6;
    let ticks = duration_s / tick_s;
    ensure!(
        (ticks - ticks.round()).abs() < 1e-9 && (1.0..=65535.0).contains(&ticks.round()),
        "the movement lasts {} s, not a whole number (1-65535) of {tick_s} s ticks",
        crate::io::short(duration_s)
    );
    Ok(ticks.round() as u16)
}

/// The blob of a ProMP's mean for any robot: the profile's joint limits and control tick, a velocity
/// limit (rad/s) per joint; checked against the profile as the firmware checks it at load
/// ([`Replay::new`]).
///
/// # Errors
/// When the ProMP's duration is not a whole number of the profile's ticks (at most 65535), a
/// velocity limit is not finite and positive, a value does not fit the blob (non-finite, out of
/// range), the blob exceeds the robot profile (naming the joint, the time and the value), or a
/// joint's velocity limit is below the mean movement's peak speed of that joint (the controller
/// would slow the movement down and reshape it: the blob would not replay the skill; naming the
/// joint and the time).
pub fn blob_for<const J: usize, const B: usize, const D: usize>(
    promp: &ProMp<f64, J, B, D>,
    profile: &RobotProfile<f32, J>,
    velocity_limit: [f64; J],
) -> Result<SkillBlob<J, B>> {
    for v in velocity_limit {
        ensure!(
            v.is_finite() && v > 0.0,
            "the velocity limit must be finite and positive (rad/s), got {v}"
        );
    }
    let basis = promp.basis();
    let ticks = ticks_of(basis.duration(), profile.tick_us)?;
    let weights = blob_weights::<J, B, D>(promp.mean());
    let blob = SkillBlob::new(
        basis.width() as f32,
        profile.tick_us,
        ticks,
        profile.position_limits,
        velocity_limit.map(|v| v as f32),
        weights,
    )
    .map_err(|e| anyhow!("the skill does not fit the firmware blob: {e}"))?;
    Replay::new(&blob, profile).map_err(|e| {
        anyhow!(
            "the skill exceeds the robot profile (error code {}): {e}",
            e.code()
        )
    })?;
    // Each joint's peak speed in the mean, over the ticks the firmware replays (unclamped), and the
    // first tick it is reached.
    let mut pass = Replay::new_unchecked(&blob, profile);
    let mut peak = [(0.0f32, 0u16); J];
    let mut n = 0u16;
    while let Some(sp) = pass.tick_unclamped() {
        n += 1;
        for (j, v) in sp.velocity.iter().enumerate() {
            if v.abs() > peak[j].0 {
                peak[j] = (v.abs(), n);
            }
        }
    }
    // of the joints over their limit, the fastest (the earliest, then the first, on a tie)
    let over = (0..J)
        .filter(|&j| peak[j].0 > velocity_limit[j] as f32)
        .max_by(|&a, &b| {
            peak[a]
                .0
                .total_cmp(&peak[b].0)
                .then(peak[b].1.cmp(&peak[a].1))
                .then(b.cmp(&a))
        });
    if let Some(j) = over {
        let (speed, at) = peak[j];
        anyhow::bail!(
            "the velocity limit {} rad/s is below the skill's peak joint speed {speed:.3} rad/s \
             (joint {j} at t = {:.3} s): the controller would slow the movement down and reshape \
             it; give at least {speed:.3}",
            velocity_limit[j],
            f64::from(at) * f64::from(profile.tick_us) / 1e6
        );
    }
    Ok(blob)
}

/// The bytes of `blob`.
pub fn encode<const J: usize, const B: usize>(blob: &SkillBlob<J, B>) -> Vec<u8> {
    let mut bytes = vec![0u8; encoded_len(J, B)];
    // The buffer has exactly the blob's length, so encoding cannot fail.
    let n = blob.encode(&mut bytes).unwrap_or(0);
    bytes.truncate(n);
    bytes
}
