//! The robot profile: what the controller knows about its robot and never takes from a skill blob.
//!
//! A blob's CRC proves that its bytes are the ones written, not that they are safe to execute:
//! anyone can recompute a checksum. The controller therefore owns the physical limits — per-joint
//! position range, maximum speed and acceleration, the control tick and the longest movement it
//! accepts — compiled into the firmware (and used by the host's `reprise replay`), and refuses a blob
//! that exceeds them ([`ProfileError`], checked by [`crate::tick::Replay::new`]).
//!
//! | check | error | code |
//! |---|---|---|
//! | the blob's tick equals the profile's | [`ProfileError::TickPeriod`] | 11 |
//! | the blob's tick count is at most `max_ticks` | [`ProfileError::TickCount`] | 12 |
//! | the blob's position limits lie within the profile's | [`ProfileError::PositionLimits`] | 13 |
//! | the blob's velocity limits are at most the profile's max speed | [`ProfileError::VelocityLimit`] | 14 |
//! | the mean trajectory stays within the range, widened by `range_tolerance` | [`ProfileError::OutOfRange`] | 15 |
//! | the mean trajectory's speed stays at most the max speed | [`ProfileError::TooFast`] | 16 |
//!
//! The codes continue those of [`crate::BlobError::code`] (1-9), so one number names any refusal.
//! The last two checks replay the whole movement once, unclamped, at load ([`crate::tick`]): the same
//! `f32` code as every tick, so host and microcontroller decide alike, at the cost of `N` tick
//! evaluations (1250 for the pusher, about 0.2 M instructions, once).
//!
//! Everything the replay commands is then limited to the profile ([`crate::tick::Replay::tick`]):
//! positions to the range, the per-tick change to `max_speed * dt`, the change of that change to
//! `max_acceleration * dt^2`. Where a blob's own limits are narrower than the profile's, the narrower
//! ones apply (the intersection: a blob can restrict a skill further, never widen the robot's limits).
//!
//! The profile is written in `f64` (SI units, as the host simulation uses it) and converted once, at
//! compile time, to the controller's `f32` ([`RobotProfile::to_f32`], rounding to nearest: the same
//! `f32` limits that `reprise export` writes into a blob).

use crate::blob::SkillBlob;

/// A robot's physical limits, `J` joints, in scalar `T` (`f64` as written, `f32` on the controller).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotProfile<T, const J: usize> {
    /// Per joint `[min, max]` position (rad).
    pub position_limits: [[T; 2]; J],
    /// Per joint maximum speed (rad/s).
    pub max_speed: [T; J],
    /// Per joint maximum acceleration (rad/s²).
    pub max_acceleration: [T; J],
    /// How far (rad) a skill's mean trajectory may leave the position range and still be accepted;
    /// the replay clamps such excursions to the range.
    pub range_tolerance: T,
    /// The control tick (µs).
    pub tick_us: u16,
    /// The longest movement accepted, in ticks (bounds the load-time check and the movement).
    pub max_ticks: u16,
}

/// The profile of the planar pusher arm of the simulation (`reprise_sim::scene`): 3 joints, 4 ms tick.
///
/// - Position limits: the arm's joint limits, `reprise_sim::scene::JOINT_LIMITS`.
/// - Max speed 3 rad/s and max acceleration 3 rad/s² per joint: about twice the largest values of
///   the mean movements measured over every library skill of both datasets (peak speed 1.445 rad/s,
///   peak acceleration 1.400 rad/s²) and 30 learned skills (both datasets, targets 1, 3, 4, 7, 9,
///   full / partial / baseline, 40 iterations: 1.448 rad/s, 1.397 rad/s²), rounded up to a whole
///   number (`host-sim/tests/profile_evidence.rs` prints the table). 3 rad/s is also the velocity
///   limit that `reprise export` writes by default.
/// - Range tolerance 0.05 rad: every library skill stays inside the range (closest: B-3, joint 2 at
///   -2.692 rad); one of the 30 learned skills leaves it (A-3 full transfer, joint 2 down to
///   -2.825 rad, which the simulation executed clamped) and is refused.
/// - Tick 4000 µs, the simulation's; at most 2500 ticks (10 s, twice the 5 s movements).
pub const PLANAR_PUSHER: RobotProfile<f64, 3> = RobotProfile {
    position_limits: [[-2.0, 2.0], [-2.7, 2.7], [-2.7, 2.7]],
    max_speed: [3.0; 3],
    max_acceleration: [3.0; 3],
    range_tolerance: 0.05,
    tick_us: 4000,
    max_ticks: 2500,
};

/// [`PLANAR_PUSHER`] as the controller uses it (`f32`, converted at compile time).
pub const PLANAR_PUSHER_F32: RobotProfile<f32, 3> = {
    let p = PLANAR_PUSHER.to_f32();
    assert!(p.is_valid(), "the planar pusher's profile is invalid");
    p
};

impl<const J: usize> RobotProfile<f64, J> {
    /// The controller's `f32` profile (every value rounded to the nearest `f32`).
    pub const fn to_f32(&self) -> RobotProfile<f32, J> {
        let mut out = RobotProfile {
            position_limits: [[0.0f32; 2]; J],
            max_speed: [0.0f32; J],
            max_acceleration: [0.0f32; J],
            range_tolerance: self.range_tolerance as f32,
            tick_us: self.tick_us,
            max_ticks: self.max_ticks,
        };
        let mut j = 0;
        while j < J {
            out.position_limits[j] = [
                self.position_limits[j][0] as f32,
                self.position_limits[j][1] as f32,
            ];
            out.max_speed[j] = self.max_speed[j] as f32;
            out.max_acceleration[j] = self.max_acceleration[j] as f32;
            j += 1;
        }
        out
    }
}

impl<const J: usize> RobotProfile<f32, J> {
    /// `true` when every limit is finite, every range non-empty (`min < max`), every speed
    /// positive, every acceleration at least four `f32` rounding steps of a position per tick
    /// (`a dt^2 >= 4 epsilon max(|min|, |max|)`: 0.12 rad/s² for a ±4 rad range at 4 ms), the
    /// tolerance non-negative, and tick and tick count non-zero. A `const fn`, so that a firmware
    /// can assert it at compile time.
    pub const fn is_valid(&self) -> bool {
        let mut j = 0;
        while j < J {
            let [lo, hi] = self.position_limits[j];
            let (v, a) = (self.max_speed[j], self.max_acceleration[j]);
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return false;
            }
            // `a > 0` follows from the floor below (`largest > 0` for any `lo < hi`).
            if !(v.is_finite() && v > 0.0 && a.is_finite()) {
                return false;
            }
            // The acceleration of one tick, `A = a dt^2`, at least four rounding steps of an `f32`
            // position in the range, the premise of the limiter's braking rule (`crate::tick`):
            // below it the commanded positions cannot realise the braking planned, and a joint can
            // reach its limit at speed (seen at `A` = 0.02-0.3 rounding steps). `a`, `lo`, `hi` are
            // finite here, so the plain comparison is exact.
            let dt = self.tick_us as f32 * 1e-6;
            let largest = if -lo > hi { -lo } else { hi };
            if a * dt * dt < 4.0 * f32::EPSILON * largest {
                return false;
            }
            j += 1;
        }
        self.range_tolerance.is_finite()
            && self.range_tolerance >= 0.0
            && self.tick_us > 0
            && self.max_ticks > 0
    }

    /// The control tick in seconds.
    pub fn tick_s(&self) -> f32 {
        f32::from(self.tick_us) * 1e-6
    }

    /// The cheap checks of a blob against the profile: its tick, tick count, position limits and
    /// velocity limits (the first four rows of the module's table). The trajectory checks are
    /// [`crate::tick::Replay::new`]'s.
    ///
    /// # Errors
    /// The first [`ProfileError`] found, in the order of the module's table (joints in index order).
    pub fn check_header<const B: usize>(&self, blob: &SkillBlob<J, B>) -> Result<(), ProfileError> {
        if blob.tick_us() != self.tick_us {
            return Err(ProfileError::TickPeriod {
                blob_us: blob.tick_us(),
                profile_us: self.tick_us,
            });
        }
        if blob.ticks() > self.max_ticks {
            return Err(ProfileError::TickCount {
                ticks: blob.ticks(),
                max: self.max_ticks,
            });
        }
        for (joint, (b, p)) in blob
            .position_limits()
            .iter()
            .zip(&self.position_limits)
            .enumerate()
        {
            if b[0] < p[0] || b[1] > p[1] {
                return Err(ProfileError::PositionLimits {
                    joint,
                    min: b[0],
                    max: b[1],
                    profile_min: p[0],
                    profile_max: p[1],
                });
            }
        }
        for (joint, (b, p)) in blob
            .velocity_limits()
            .iter()
            .zip(&self.max_speed)
            .enumerate()
        {
            if *b > *p {
                return Err(ProfileError::VelocityLimit {
                    joint,
                    limit: *b,
                    max: *p,
                });
            }
        }
        Ok(())
    }
}

/// Why a (well-formed, CRC-valid) blob exceeds the robot profile. Joints are numbered from 0, as
/// in the blob; `time_s` is the phase's time `n * tick` (0 is the start, `N * tick` the end).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ProfileError {
    /// The blob's tick is not the controller's.
    TickPeriod {
        /// The blob's tick (µs).
        blob_us: u16,
        /// The profile's tick (µs).
        profile_us: u16,
    },
    /// The movement is longer than the profile accepts.
    TickCount {
        /// The blob's tick count.
        ticks: u16,
        /// The profile's largest tick count.
        max: u16,
    },
    /// A joint's position limits in the blob reach beyond the profile's.
    PositionLimits {
        /// The joint.
        joint: usize,
        /// The blob's minimum (rad).
        min: f32,
        /// The blob's maximum (rad).
        max: f32,
        /// The profile's minimum (rad).
        profile_min: f32,
        /// The profile's maximum (rad).
        profile_max: f32,
    },
    /// A joint's velocity limit in the blob exceeds the profile's max speed.
    VelocityLimit {
        /// The joint.
        joint: usize,
        /// The blob's limit (rad/s).
        limit: f32,
        /// The profile's max speed (rad/s).
        max: f32,
    },
    /// The mean trajectory leaves a joint's range by more than the tolerance.
    OutOfRange {
        /// The joint.
        joint: usize,
        /// When (s from the start of the movement).
        time_s: f32,
        /// The position there (rad).
        position: f32,
        /// The profile's minimum (rad).
        min: f32,
        /// The profile's maximum (rad).
        max: f32,
        /// The tolerance (rad).
        tolerance: f32,
    },
    /// The mean trajectory is faster than a joint's max speed.
    TooFast {
        /// The joint.
        joint: usize,
        /// When (s from the start of the movement).
        time_s: f32,
        /// The speed there (rad/s, absolute value).
        speed: f32,
        /// The profile's max speed (rad/s).
        max: f32,
    },
}

impl ProfileError {
    /// A small number per variant for a firmware to report; continues [`crate::BlobError::code`].
    pub const fn code(&self) -> u8 {
        match self {
            Self::TickPeriod { .. } => 11,
            Self::TickCount { .. } => 12,
            Self::PositionLimits { .. } => 13,
            Self::VelocityLimit { .. } => 14,
            Self::OutOfRange { .. } => 15,
            Self::TooFast { .. } => 16,
        }
    }
}

/// A limit for a message: plain below 1e6 in magnitude (`2.7`), in exponent form beyond (`3.4e38`).
struct Num(f32);

impl core::fmt::Display for Num {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        if self.0.abs() < 1e6 {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

impl core::fmt::Display for ProfileError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::TickPeriod {
                blob_us,
                profile_us,
            } => write!(
                f,
                "the blob's tick is {blob_us} us, the controller's {profile_us} us"
            ),
            Self::TickCount { ticks, max } => {
                write!(
                    f,
                    "the movement has {ticks} ticks, at most {max} are accepted"
                )
            }
            Self::PositionLimits {
                joint,
                min,
                max,
                profile_min,
                profile_max,
            } => write!(
                f,
                "joint {joint}: the blob's limits [{}, {}] rad reach beyond the robot's \
                 [{profile_min}, {profile_max}] rad",
                Num(*min),
                Num(*max)
            ),
            Self::VelocityLimit { joint, limit, max } => write!(
                f,
                "joint {joint}: the blob's velocity limit {} rad/s exceeds the robot's max \
                 speed {max} rad/s",
                Num(*limit)
            ),
            Self::OutOfRange {
                joint,
                time_s,
                position,
                min,
                max,
                tolerance,
            } => write!(
                f,
                "joint {joint} at t = {time_s:.3} s: the mean trajectory is at {} rad, outside \
                 the robot's range [{min}, {max}] rad by more than {tolerance} rad",
                Num(*position)
            ),
            Self::TooFast {
                joint,
                time_s,
                speed,
                max,
            } => write!(
                f,
                "joint {joint} at t = {time_s:.3} s: the mean trajectory moves at {} rad/s, above \
                 the robot's max speed {max} rad/s",
                Num(*speed)
            ),
        }
    }
}

impl core::error::Error for ProfileError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pusher_profile_is_valid_and_converts_to_the_nearest_f32() {
        assert!(PLANAR_PUSHER_F32.is_valid());
        assert_eq!(PLANAR_PUSHER_F32.position_limits[1][1], 2.7f64 as f32);
        assert_eq!(PLANAR_PUSHER_F32.tick_s(), 0.004);
        let mut bad = PLANAR_PUSHER_F32;
        bad.position_limits[2] = [1.0, 1.0];
        assert!(!bad.is_valid());
        let mut bad = PLANAR_PUSHER_F32;
        bad.max_acceleration[0] = 0.0;
        assert!(!bad.is_valid());
        let mut bad = PLANAR_PUSHER_F32;
        bad.max_speed[0] = f32::INFINITY;
        assert!(!bad.is_valid());
    }

    /// Each condition of `is_valid` refuses alone, at its bound: a zero speed, tick or tick count
    /// and a negative tolerance are invalid; a zero tolerance is valid.
    #[test]
    fn each_profile_condition_refuses_alone() {
        let p = PLANAR_PUSHER_F32;
        let invalid: [fn(&mut RobotProfile<f32, 3>); 7] = [
            |q| q.max_speed[1] = 0.0,
            |q| q.max_acceleration[2] = 0.0,
            // Just below four rounding steps of 2.7 rad per 4 ms tick.
            |q| q.max_acceleration[2] = 0.99 * 4.0 * f32::EPSILON * 2.7 / (0.004 * 0.004),
            |q| q.range_tolerance = -0.01,
            |q| q.range_tolerance = f32::NAN,
            |q| q.tick_us = 0,
            |q| q.max_ticks = 0,
        ];
        for (i, edit) in invalid.iter().enumerate() {
            let mut q = p;
            edit(&mut q);
            assert!(!q.is_valid(), "edit {i} should make the profile invalid");
        }
        let mut q = p;
        q.range_tolerance = 0.0;
        assert!(q.is_valid());
        q.max_acceleration[2] = 1.01 * 4.0 * f32::EPSILON * 2.7 / (0.004 * 0.004);
        assert!(q.is_valid());
    }

    /// The acceleration floor is measured from the limit farther from zero, on either side: at 0.99
    /// of the floor for 2.7 rad refused, at 1.01 accepted, with the other limit at 1 rad.
    #[test]
    fn the_acceleration_floor_follows_the_larger_limit() {
        let floor = 4.0 * f32::EPSILON * 2.7 / (0.004 * 0.004);
        for range in [[-2.7, 1.0], [-1.0, 2.7]] {
            let mut q = PLANAR_PUSHER_F32;
            q.position_limits[1] = range;
            q.max_acceleration[1] = 0.99 * floor;
            assert!(!q.is_valid(), "{range:?} at 0.99 of the floor");
            q.max_acceleration[1] = 1.01 * floor;
            assert!(q.is_valid(), "{range:?} at 1.01 of the floor");
        }
    }

    /// Exactly at the floor (`a dt^2` equal to `4 epsilon` times the larger limit, as `f32` computes
    /// it) a profile is valid; one `f32` step of acceleration below, it is not.
    #[test]
    fn a_profile_exactly_at_the_acceleration_floor_is_valid() {
        let q = PLANAR_PUSHER_F32;
        let dt = q.tick_s();
        let floor = 4.0 * f32::EPSILON * 2.7f32;
        let guess = floor / (dt * dt);
        let exact = (0..64u32)
            .map(|k| f32::from_bits(guess.to_bits() - 32 + k))
            .find(|a| a * dt * dt == floor)
            .expect("an acceleration whose tick acceleration is the floor exactly");
        let below = f32::from_bits(exact.to_bits() - 1);
        assert!(below * dt * dt < floor);
        let mut at = q;
        at.max_acceleration[1] = exact;
        assert!(at.is_valid(), "at the floor: {exact}");
        at.max_acceleration[1] = below;
        assert!(!at.is_valid(), "one step below: {below}");
    }

    /// A profile without joints is still checked for its tick, tick count and tolerance.
    #[test]
    fn a_profile_without_joints_checks_the_rest() {
        let ok = RobotProfile::<f32, 0> {
            position_limits: [],
            max_speed: [],
            max_acceleration: [],
            range_tolerance: 0.0,
            tick_us: 1,
            max_ticks: 1,
        };
        assert!(ok.is_valid());
        assert!(!RobotProfile { tick_us: 0, ..ok }.is_valid());
        assert!(!RobotProfile { max_ticks: 0, ..ok }.is_valid());
        assert!(
            !RobotProfile {
                range_tolerance: -0.0001,
                ..ok
            }
            .is_valid()
        );
    }

    /// A blob for the pusher with `ticks` ticks and the given position and velocity limits.
    fn blob(ticks: u16, limits: [[f32; 2]; 3], speeds: [f32; 3]) -> SkillBlob<3, 6> {
        SkillBlob::new(0.2, 4000, ticks, limits, speeds, [[0.0; 6]; 3]).unwrap()
    }

    /// The header checks bite exactly at the profile's values: the longest movement and the
    /// profile's own limits are accepted; one tick more, a minimum below or a maximum above the
    /// profile's (each alone) and a faster limit are refused, naming the joint.
    #[test]
    fn header_checks_bite_at_the_profiles_values() {
        let p = PLANAR_PUSHER_F32;
        let limits = p.position_limits;
        let speeds = p.max_speed;
        assert_eq!(p.check_header(&blob(p.max_ticks, limits, speeds)), Ok(()));
        assert!(matches!(
            p.check_header(&blob(p.max_ticks + 1, limits, speeds)),
            Err(ProfileError::TickCount { .. })
        ));
        let mut low = limits;
        low[1][0] -= 0.01;
        assert!(matches!(
            p.check_header(&blob(1250, low, speeds)),
            Err(ProfileError::PositionLimits { joint: 1, .. })
        ));
        let mut high = limits;
        high[2][1] += 0.01;
        assert!(matches!(
            p.check_header(&blob(1250, high, speeds)),
            Err(ProfileError::PositionLimits { joint: 2, .. })
        ));
        let mut inner = limits;
        inner[0] = [limits[0][0] + 0.5, limits[0][1] - 0.5];
        assert_eq!(p.check_header(&blob(1250, inner, speeds)), Ok(()));
        let mut fast = speeds;
        fast[0] += 0.01;
        assert!(matches!(
            p.check_header(&blob(1250, limits, fast)),
            Err(ProfileError::VelocityLimit { joint: 0, .. })
        ));
    }

    /// Limits below 1e6 in magnitude print plainly, from 1e6 on in exponent form.
    #[test]
    fn limits_print_plainly_below_a_million() {
        assert_eq!(std::format!("{}", Num(999_999.0)), "999999");
        assert_eq!(std::format!("{}", Num(1e6)), "1e6");
        assert_eq!(std::format!("{}", Num(-2.7)), "-2.7");
    }

    #[test]
    fn messages_name_the_joint_the_time_and_the_value() {
        let e = ProfileError::OutOfRange {
            joint: 2,
            time_s: 2.104,
            position: -2.825,
            min: -2.7,
            max: 2.7,
            tolerance: 0.05,
        };
        assert_eq!(
            std::format!("{e}"),
            "joint 2 at t = 2.104 s: the mean trajectory is at -2.825 rad, outside the robot's \
             range [-2.7, 2.7] rad by more than 0.05 rad"
        );
        let e = ProfileError::PositionLimits {
            joint: 0,
            min: -3.4e38,
            max: 3.4e38,
            profile_min: -2.0,
            profile_max: 2.0,
        };
        assert_eq!(
            std::format!("{e}"),
            "joint 0: the blob's limits [-3.4e38, 3.4e38] rad reach beyond the robot's [-2, 2] rad"
        );
    }

    #[test]
    fn error_codes_are_distinct_and_continue_the_blob_codes() {
        let errors = [
            ProfileError::TickPeriod {
                blob_us: 0,
                profile_us: 0,
            },
            ProfileError::TickCount { ticks: 0, max: 0 },
            ProfileError::PositionLimits {
                joint: 0,
                min: 0.0,
                max: 0.0,
                profile_min: 0.0,
                profile_max: 0.0,
            },
            ProfileError::VelocityLimit {
                joint: 0,
                limit: 0.0,
                max: 0.0,
            },
            ProfileError::OutOfRange {
                joint: 0,
                time_s: 0.0,
                position: 0.0,
                min: 0.0,
                max: 0.0,
                tolerance: 0.0,
            },
            ProfileError::TooFast {
                joint: 0,
                time_s: 0.0,
                speed: 0.0,
                max: 0.0,
            },
        ];
        for (i, a) in errors.iter().enumerate() {
            assert!(a.code() > 9, "{a:?} collides with the blob codes 1-9");
            for b in &errors[i + 1..] {
                assert_ne!(a.code(), b.code());
            }
        }
    }
}
