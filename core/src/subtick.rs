//! Setpoints between ticks: a skill replayed for an inner loop that runs `m` times faster than the
//! skill's tick, every sub-tick setpoint within the robot profile's range, speed and acceleration.
//!
//! The tick replay ([`crate::Replay`]) runs with the profile's acceleration bound divided by `m`,
//! and its positions are interpolated linearly over the `m` sub-ticks of each tick. With the tick
//! `dt`, the inner period `dt / m` and the tick's steps `d_k = p_k - p_(k-1)`, the limiter keeps
//! `|d_k| <= vmax dt` and `|d_k - d_(k-1)| <= (amax / m) dt^2`, so at the inner rate
//!
//! ```text
//! position  q = p_(k-1) + (i / m) d_k,  i = 1..m    (a convex combination: inside the range)
//! step      d_k / m <= vmax (dt / m)                (the speed bound at the inner rate)
//! velocity  d_k / dt                                (the feed-forward; constant over a tick)
//! change of step: 0 inside a tick, (d_k - d_(k-1)) / m <= amax (dt / m)^2 at its end
//! ```
//!
//! so the inner sequence keeps the acceleration bound as well, and its velocity changes by at most
//! `amax dt / m` per sub-tick, i.e. `amax`. The price is the tick movement's own acceleration bound,
//! `amax / m`: where the mean accelerates harder, the limiter shapes it more than at the tick rate.
//! At `m = 1` nothing changes: every setpoint is [`crate::Replay::tick`]'s, bit for bit. Positions are
//! `f32`: the bounds hold to their rounding (a few last bits of a position, which at high rates
//! exceed the acceleration bound's `amax (dt / m)^2` of position per sub-tick squared); the velocity
//! feed-forward, a difference of two positions over the tick, inherits the same rounding divided by
//! the tick (the property test allows both, and finds nothing beyond them).
//!
//! The profile with `amax / m` must still be valid ([`RobotProfile::is_valid`]: the acceleration
//! of one tick at least four `f32` rounding steps of a position), which bounds the rate: 37 for
//! the planar pusher at 4 ms, 7 for the Panda's limits at 1 ms ([`SubTicks::max_rate`]).
//!
//! # Example
//! ```
//! use reprise_core::{RobotProfile, SkillBlob, SubTicks};
//! let blob = SkillBlob::<1, 4>::new(0.5, 4000, 250, [[-1.0, 1.0]], [2.0], [[0.0, 0.2, 0.4, 0.5]])?;
//! let profile = RobotProfile {
//!     position_limits: [[-1.0f32, 1.0]],
//!     max_speed: [3.0],
//!     max_acceleration: [3.0],
//!     range_tolerance: 0.0,
//!     tick_us: 4000,
//!     max_ticks: 2500,
//! };
//! let mut inner = SubTicks::new(&blob, &profile, 8)?; // a 2 kHz loop under a 250 Hz skill
//! let mut n = 0;
//! while let Some(sp) = inner.next() {
//!     assert!(sp.position[0].abs() <= 1.0);
//!     n += 1;
//! }
//! assert_eq!(n, 8 * 250);
//! # Ok::<(), Box<dyn core::error::Error>>(())
//! ```

use crate::blob::SkillBlob;
use crate::profile::{ProfileError, RobotProfile};
use crate::tick::{Replay, Setpoint, clamp, min};

/// Why a sub-tick replay was refused.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SubTickError {
    /// A rate of 0, or one above [`SubTicks::max_rate`] of the profile.
    Rate {
        /// The rate asked for.
        rate: u16,
        /// The largest the profile allows.
        max: u16,
    },
    /// The blob exceeds the profile ([`Replay::new`]).
    Profile(ProfileError),
}

impl core::fmt::Display for SubTickError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Rate { rate, max } => write!(
                f,
                "an inner rate of {rate} ticks per skill tick is outside 1-{max}: above it the \
                 acceleration bound divided by the rate is below four f32 rounding steps of a \
                 position per tick"
            ),
            Self::Profile(e) => write!(f, "{e}"),
        }
    }
}

impl SubTickError {
    /// A small integer for a firmware to report: 17 for [`SubTickError::Rate`], the profile's
    /// own code (11-16, [`ProfileError::code`]) for [`SubTickError::Profile`].
    pub const fn code(&self) -> u8 {
        match self {
            Self::Rate { .. } => 17,
            Self::Profile(e) => e.code(),
        }
    }
}

impl core::error::Error for SubTickError {}

impl From<ProfileError> for SubTickError {
    fn from(e: ProfileError) -> Self {
        Self::Profile(e)
    }
}

/// The replay of a skill at `rate` setpoints per skill tick (see the module docs).
#[derive(Debug, Clone)]
pub struct SubTicks<const J: usize, const B: usize> {
    replay: Replay<J, B>,
    rate: u16,
    /// The position commanded at the end of the previous tick.
    from: [f32; J],
    /// The current tick's setpoint.
    to: Setpoint<J>,
    /// The sub-tick of the current tick to give next, 1..=rate; `rate + 1`: take the next tick.
    i: u16,
    /// Whether the current tick is one of the hold's (not of the movement).
    holding: bool,
    inv_dt: f32,
    vmax: [f32; J],
}

impl<const J: usize, const B: usize> SubTicks<J, B> {
    /// The largest rate `profile` allows: the largest `m` for which `amax / m` still makes a valid
    /// profile (at most `u16::MAX`; 0 when the profile itself is invalid).
    pub fn max_rate(profile: &RobotProfile<f32, J>) -> u16 {
        if !profile.is_valid() {
            return 0;
        }
        // `is_valid` is monotone in the acceleration: bisect on the rate
        let (mut lo, mut hi) = (1u32, u32::from(u16::MAX) + 1);
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if slowed(profile, mid as f32).is_valid() {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo as u16
    }

    /// The replay of `blob` under `profile` at `rate` setpoints per tick, after [`Replay::new`]'s
    /// checks (with the acceleration bound divided by `rate`).
    ///
    /// # Errors
    /// [`SubTickError::Rate`] for a rate of 0 or above [`SubTicks::max_rate`];
    /// [`SubTickError::Profile`] for a blob the profile refuses.
    pub fn new(
        blob: &SkillBlob<J, B>,
        profile: &RobotProfile<f32, J>,
        rate: u16,
    ) -> Result<Self, SubTickError> {
        let max = Self::max_rate(profile);
        if rate == 0 || rate > max {
            return Err(SubTickError::Rate { rate, max });
        }
        let slow = slowed(profile, f32::from(rate));
        let mut replay = Replay::new(blob, &slow)?;
        let start = replay.hold().position;
        let mut vmax = [0.0f32; J];
        for (j, v) in vmax.iter_mut().enumerate() {
            *v = min(profile.max_speed[j], blob.velocity_limits()[j]);
        }
        Ok(Self {
            replay,
            rate,
            from: start,
            to: Setpoint {
                position: start,
                velocity: [0.0; J],
            },
            i: rate + 1,
            holding: false,
            inv_dt: 1.0 / profile.tick_s(),
            vmax,
        })
    }

    /// Setpoints per skill tick.
    pub fn rate(&self) -> u16 {
        self.rate
    }

    /// Ticks of the movement (skill ticks, not sub-ticks).
    pub fn ticks(&self) -> u16 {
        self.replay.ticks()
    }

    /// The index of the next skill tick to start (`ticks()` once the movement is over).
    pub fn next_tick(&self) -> u16 {
        self.replay.next_tick()
    }

    /// `true` when the last sub-tick left every joint at rest: the slowed tick replay is at rest
    /// ([`Replay::at_rest`]) and the current tick's interpolation stands still or is over.
    pub fn at_rest(&self) -> bool {
        self.replay.at_rest() && (self.i > self.rate || self.from == self.to.position)
    }

    /// The next sub-tick's setpoint, `None` after the last (then command [`SubTicks::hold`] at
    /// every sub-tick).
    #[allow(clippy::should_implement_trait)] // a fallible state machine, as `Replay::tick`
    pub fn next(&mut self) -> Option<Setpoint<J>> {
        if self.rate == 1 {
            return self.replay.tick();
        }
        if self.i > self.rate {
            let to = self.replay.tick()?;
            self.begin(to, false);
        } else if self.holding && self.replay.finished() {
            // The hold's tick under way after the movement: `hold` finishes it.
            return None;
        }
        Some(self.sub_tick())
    }

    /// The setpoint when there is no sub-tick of the movement to give (before its start, after
    /// its end, or to stop it early): before the first tick the start posture (zero velocity, the
    /// movement not delayed); after a tick [`Replay::hold`] of the slowed replay once per skill
    /// tick, interpolated over its sub-ticks as the movement's are, so the joints brake to rest
    /// within the same bounds. A tick already begun (of the movement or of the hold) is finished
    /// first, by `hold` or by [`SubTicks::next`], so that the positions stay continuous. At rate 1
    /// it is [`Replay::hold`].
    pub fn hold(&mut self) -> Setpoint<J> {
        if self.rate == 1 {
            return self.replay.hold();
        }
        if self.i > self.rate {
            if self.replay.next_tick() == 0 {
                return Setpoint {
                    position: self.to.position,
                    velocity: [0.0; J],
                };
            }
            let to = self.replay.hold();
            self.begin(to, true);
        }
        self.sub_tick()
    }

    /// Start interpolating towards the next tick's setpoint.
    fn begin(&mut self, to: Setpoint<J>, holding: bool) {
        self.from = self.to.position;
        self.to = to;
        self.i = 1;
        self.holding = holding;
    }

    /// The current sub-tick of the current tick: the tick's end position at its last sub-tick,
    /// the linear interpolation (clamped between the tick's ends) before; the tick's step over the
    /// tick as velocity.
    fn sub_tick(&mut self) -> Setpoint<J> {
        let i = self.i;
        self.i += 1;
        let mut out = self.to;
        if i >= self.rate {
            for j in 0..J {
                out.velocity[j] = self.velocity(j);
            }
            return out;
        }
        let frac = f32::from(i) / f32::from(self.rate);
        for j in 0..J {
            let (a, b) = (self.from[j], self.to.position[j]);
            let (lo, hi) = if a < b { (a, b) } else { (b, a) };
            out.position[j] = clamp(a + frac * (b - a), lo, hi);
            out.velocity[j] = self.velocity(j);
        }
        out
    }

    /// The current tick's step of joint `j < J` over the tick, clamped to the speed bound. Always
    /// inlined into the loops over `0..J`, which bound `j`: as a function of its own (the C
    /// library at opt-level "s" on the Cortex-M4F made it one) its indexing kept a bounds check,
    /// a panic path.
    #[inline(always)]
    fn velocity(&self, j: usize) -> f32 {
        let m = self.vmax[j];
        clamp((self.to.position[j] - self.from[j]) * self.inv_dt, -m, m)
    }
}

/// `profile` with every acceleration bound divided by `rate`.
fn slowed<const J: usize>(profile: &RobotProfile<f32, J>, rate: f32) -> RobotProfile<f32, J> {
    let mut p = *profile;
    for a in p.max_acceleration.iter_mut() {
        *a /= rate;
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PLANAR_PUSHER_F32;
    use proptest::prelude::*;

    fn ulp(x: f32) -> f32 {
        f32::from_bits(x.abs().to_bits() + 1) - x.abs()
    }

    /// Hand-computed bounds: the pusher's `amax dt^2 = 3 x 0.004^2 = 4.8e-5` against
    /// `4 eps 2.7 = 1.29e-6` (its widest limit, assumed here as the profile's) allows 37.
    #[test]
    fn the_largest_rate_follows_from_f32_resolution() {
        let m = SubTicks::<3, 6>::max_rate(&PLANAR_PUSHER_F32);
        let largest = PLANAR_PUSHER_F32
            .position_limits
            .iter()
            .flatten()
            .fold(0.0f32, |a, x| a.max(x.abs()));
        let a = 3.0f32 * 0.004 * 0.004;
        let by_hand = (a / (4.0 * f32::EPSILON * largest)) as u16;
        assert!(m.abs_diff(by_hand) <= 1, "{m} against {by_hand}");
        assert!(slowed(&PLANAR_PUSHER_F32, f32::from(m)).is_valid());
        assert!(!slowed(&PLANAR_PUSHER_F32, f32::from(m) + 1.0).is_valid());
    }

    fn blob_strategy() -> impl Strategy<Value = (SkillBlob<2, 5>, RobotProfile<f32, 2>)> {
        (
            proptest::collection::vec(-0.8f32..0.8, 10),
            0.15f32..0.6,
            250u16..1000,
            4.0f32..10.0,
            0.5f32..30.0,
            prop_oneof![Just(1000u16), Just(4000u16)],
        )
            .prop_map(|(w, width, ticks, vmax, amax, tick_us)| {
                let weights = [
                    [w[0], w[1], w[2], w[3], w[4]],
                    [w[5], w[6], w[7], w[8], w[9]],
                ];
                let limits = [[-2.0, 2.0], [-1.8, 1.6]];
                let blob =
                    SkillBlob::new(width, tick_us, ticks, limits, [vmax; 2], weights).unwrap();
                let profile = RobotProfile {
                    position_limits: limits,
                    max_speed: [vmax; 2],
                    max_acceleration: [amax; 2],
                    range_tolerance: 10.0,
                    tick_us,
                    max_ticks: 1000,
                };
                (blob, profile)
            })
    }

    proptest! {
        #![proptest_config(crate::testing::seeded(96, 0x5b71c))]
        /// At rate 1 every setpoint is the tick's, bit for bit, the hold's too; at any allowed rate
        /// every sub-tick of the movement and of the hold until rest keeps the range, the speed
        /// (positions' steps and the velocity) and the acceleration (the change of step and of
        /// velocity), both to the rounding of the positions (two last bits of the widest limit per
        /// position), and every tick's end is the slowed tick replay's position.
        #[test]
        fn every_sub_tick_keeps_the_profile((blob, profile) in blob_strategy(), pick in 0.0f64..1.0) {
            prop_assume!(profile.is_valid() && Replay::new(&blob, &profile).is_ok());
            let mut one = SubTicks::new(&blob, &profile, 1).unwrap();
            let mut plain = Replay::new(&blob, &profile).unwrap();
            while let Some(a) = plain.tick() {
                let b = one.next().unwrap();
                prop_assert_eq!(a.position.map(f32::to_bits), b.position.map(f32::to_bits));
                prop_assert_eq!(a.velocity.map(f32::to_bits), b.velocity.map(f32::to_bits));
            }
            prop_assert!(one.next().is_none());
            for _ in 0..8 {
                let (a, b) = (plain.hold(), one.hold());
                prop_assert_eq!(a.position.map(f32::to_bits), b.position.map(f32::to_bits));
                prop_assert_eq!(a.velocity.map(f32::to_bits), b.velocity.map(f32::to_bits));
            }
            let max = SubTicks::<2, 5>::max_rate(&profile);
            prop_assume!(max >= 2);
            let rate = 2 + ((f64::from(max - 2)) * pick) as u16;
            let slow = slowed(&profile, f32::from(rate));
            prop_assume!(Replay::new(&blob, &slow).is_ok());
            let mut inner = SubTicks::new(&blob, &profile, rate).unwrap();
            let mut ticks = Replay::new(&blob, &slow).unwrap();
            let dt = profile.tick_s() / f32::from(rate);
            let mut prev = inner.replay.clone().hold();
            let mut prev_step = [None::<f32>; 2];
            let mut prev_vel = [None::<f32>; 2];
            let mut check = |sp: &Setpoint<2>, n: usize| -> Result<(), TestCaseError> {
                for j in 0..2 {
                    let (q, v) = (sp.position[j], sp.velocity[j]);
                    let [lo, hi] = profile.position_limits[j];
                    prop_assert!(q >= lo && q <= hi, "range: {} at {}", q, n);
                    let vmax = profile.max_speed[j];
                    prop_assert!(v.abs() <= vmax, "velocity {} at {}", v, n);
                    let r = 2.0 * ulp(hi.abs().max(lo.abs()));
                    let step = q - prev.position[j];
                    prop_assert!(step.abs() <= vmax * dt + r, "step {} at {}", step, n);
                    let amax = profile.max_acceleration[j];
                    if let Some(s) = prev_step[j] {
                        prop_assert!(
                            (step - s).abs() <= amax * dt * dt * 1.001 + 2.0 * r,
                            "change of step {} at {} (bound {})", step - s, n, amax * dt * dt
                        );
                    }
                    if let Some(u) = prev_vel[j] {
                        prop_assert!(
                            (v - u).abs() <= amax * dt * 1.001 + 2.0 * r / profile.tick_s(),
                            "change of velocity {} at {} (bound {}, rate {}, amax {}, rounding {})",
                            v - u, n, amax * dt, rate, amax, 2.0 * r / profile.tick_s()
                        );
                    }
                    prev_step[j] = Some(step);
                    prev_vel[j] = Some(v);
                }
                prev = *sp;
                Ok(())
            };
            let mut n = 0usize;
            while let Some(sp) = inner.next() {
                n += 1;
                if n.is_multiple_of(usize::from(rate)) {
                    let t = ticks.tick().unwrap();
                    prop_assert_eq!(t.position, sp.position);
                }
                check(&sp, n)?;
            }
            prop_assert_eq!(n, usize::from(rate) * usize::from(blob.ticks()));
            // The hold after the movement, within the same bounds, until rest: braking from the
            // largest speed at the slowed acceleration takes at most vmax / (amax / rate), so
            // within that (and a few ticks) the joints are at rest; at most 4000 ticks are run.
            let stop_ticks = profile.max_speed[0] * f32::from(rate)
                / profile.max_acceleration[0]
                / profile.tick_s();
            let window = 4000usize;
            let mut held = 0usize;
            while !inner.at_rest() && held < window * usize::from(rate) {
                let sp = inner.hold();
                held += 1;
                check(&sp, n + held)?;
                // After the movement `next` gives nothing, also amid a tick of the hold.
                prop_assert!(inner.next().is_none(), "a sub-tick after the movement's end");
            }
            if (stop_ticks as usize) + 4 < window {
                prop_assert!(inner.at_rest(), "no rest after {} hold sub-ticks", held);
            }
        }
    }

    #[test]
    fn a_rate_out_of_bounds_is_refused() {
        let blob = SkillBlob::<3, 6>::new(
            0.2,
            4000,
            100,
            PLANAR_PUSHER_F32.position_limits,
            [3.0; 3],
            [[0.1; 6]; 3],
        )
        .unwrap();
        let max = SubTicks::<3, 6>::max_rate(&PLANAR_PUSHER_F32);
        for rate in [0, max + 1] {
            assert_eq!(
                SubTicks::new(&blob, &PLANAR_PUSHER_F32, rate).err(),
                Some(SubTickError::Rate { rate, max })
            );
        }
        assert!(SubTicks::new(&blob, &PLANAR_PUSHER_F32, max).is_ok());
    }
}
