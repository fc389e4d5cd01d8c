//! # reprise-capi
//!
//! The controller core of [`reprise_core`] for a C or C++ firmware: decode and check a skill blob
//! against the robot profile the caller gives, then one call per control tick for the next
//! setpoint, limited to that profile. The header is `include/reprise.h` (generated from this file
//! by `cargo xtask capi`, committed; `cargo xtask ci` fails when it is stale).
//!
//! ```c
//! static reprise_replay_t replay;                   /* caller-owned; no malloc */
//! int32_t rc = reprise_replay_init(&replay, sizeof replay, blob, blob_len, &profile);
//! if (rc != REPRISE_OK) { hold_position(); report(rc); }   /* rc: the Rust error code */
//! reprise_setpoint_t sp;
//! every tick: reprise_replay_tick(&replay, &sp);  command(sp.position, sp.velocity);
//! ```
//!
//! - **State** is a [`RepriseReplay`] the caller owns ([`REPRISE_REPLAY_BYTES`] bytes, 8-byte
//!   aligned), written by [`reprise_replay_init`] and read by every other call. A state that
//!   `reprise_replay_init` did not accept is refused ([`REPRISE_ERR_NOT_INITIALISED`]).
//! - **Sub-ticks**: for a position loop at an integer multiple `m` of the control tick,
//!   [`reprise_subticks_init`] writes a [`RepriseSubTicks`] ([`REPRISE_SUBTICKS_BYTES`]) and
//!   [`reprise_subticks_next`] gives one setpoint per inner period ([`SubTicks`]: within the
//!   profile at the inner rate; at `m` = 1 the tick's, bit for bit). Its state has its own tags:
//!   a replay's state is not a sub-tick state, nor the other way round.
//! - **Codes**: `0` is success; 1-9 are [`reprise_core::BlobError::code`], 11-16
//!   [`reprise_core::ProfileError::code`] (the same numbers as the Rust firmware's exit statuses
//!   less 10), 17 [`SubTickError::code`] of a rate the profile does not allow, 40-44 this
//!   interface's own (a null pointer, a short buffer, an invalid profile, a
//!   shape this build does not hold, a state not initialised).
//! - **Shapes**: a blob of `J` joints and `B` basis functions is decoded by the code of that
//!   shape, one per shape built ([`reprise_shape_supported`]). `REPRISE_SHAPES=3x6,7x8` at build
//!   time builds only those (a firmware keeps its robot's: each shape adds its replay code to
//!   flash); unset, every shape of 1 to [`REPRISE_MAX_JOINTS`] joints and 4 to
//!   [`REPRISE_MAX_BASIS`] basis functions.
//! - **No panic** is reachable: the panic handler calls a function that no library defines, so a
//!   firmware linked with `--gc-sections` fails to link if any panic path survives optimisation
//!   (checked by the host C test and `cargo xtask qemu`).
//!
//! Every `unsafe` block of the workspace's C door is in this crate (this file and its modules
//! `buffer` and `shape`): the raw pointers of the C calls, each checked for null (and lengths for
//! size) before it is read.
#![no_std]

use core::mem::{align_of, size_of};
use reprise_core::blob::{self, BlobError, SkillBlob};
use reprise_core::{Replay, RobotProfile, Setpoint, SubTickError, SubTicks};

mod buffer;
mod shape;
use buffer::*;
use shape::*;

/// The most joints a profile or a setpoint holds.
pub const REPRISE_MAX_JOINTS: usize = 8;
/// The most basis functions per joint a blob of this interface has.
pub const REPRISE_MAX_BASIS: usize = 16;
/// The size of [`RepriseReplay`] in bytes: room for the replay state of the largest shape
/// ([`REPRISE_MAX_JOINTS`] x [`REPRISE_MAX_BASIS`]), whatever shapes a build holds.
pub const REPRISE_REPLAY_BYTES: usize = 2688;
/// [`REPRISE_REPLAY_BYTES`] in 8-byte words.
pub const REPRISE_REPLAY_WORDS: usize = 336;
/// The size of [`RepriseSubTicks`] in bytes: room for the sub-tick state of the largest shape
/// ([`REPRISE_MAX_JOINTS`] x [`REPRISE_MAX_BASIS`]), whatever shapes a build holds.
pub const REPRISE_SUBTICKS_BYTES: usize = 2824;
/// [`REPRISE_SUBTICKS_BYTES`] in 8-byte words.
pub const REPRISE_SUBTICKS_WORDS: usize = 353;

/// Success.
pub const REPRISE_OK: i32 = 0;
/// The blob does not start with `RPRS` ([`BlobError::BadMagic`]).
pub const REPRISE_ERR_BAD_MAGIC: i32 = 1;
/// The blob's format version is unknown ([`BlobError::UnknownVersion`]).
pub const REPRISE_ERR_UNKNOWN_VERSION: i32 = 2;
/// The blob's joints differ from the profile's ([`BlobError::ShapeMismatch`]).
pub const REPRISE_ERR_SHAPE_MISMATCH: i32 = 3;
/// The blob's CRC is wrong ([`BlobError::BadCrc`]).
pub const REPRISE_ERR_BAD_CRC: i32 = 4;
/// A float of the blob is not finite ([`BlobError::NonFinite`]).
pub const REPRISE_ERR_NON_FINITE: i32 = 5;
/// The blob is shorter than its shape requires ([`BlobError::Truncated`]).
pub const REPRISE_ERR_TRUNCATED: i32 = 6;
/// The blob is longer than its shape requires ([`BlobError::Oversized`]).
pub const REPRISE_ERR_OVERSIZED: i32 = 7;
/// A parameter of the blob is out of range ([`BlobError::InvalidParameter`]).
pub const REPRISE_ERR_INVALID_PARAMETER: i32 = 8;
/// The blob's tick differs from the profile's ([`reprise_core::ProfileError::TickPeriod`]).
pub const REPRISE_ERR_TICK_PERIOD: i32 = 11;
/// The blob has more ticks than the profile accepts ([`reprise_core::ProfileError::TickCount`]).
pub const REPRISE_ERR_TICK_COUNT: i32 = 12;
/// The blob's position limits exceed the profile's
/// ([`reprise_core::ProfileError::PositionLimits`]).
pub const REPRISE_ERR_POSITION_LIMITS: i32 = 13;
/// The blob's velocity limits exceed the profile's
/// ([`reprise_core::ProfileError::VelocityLimit`]).
pub const REPRISE_ERR_VELOCITY_LIMIT: i32 = 14;
/// The mean movement leaves the profile's range ([`reprise_core::ProfileError::OutOfRange`]).
pub const REPRISE_ERR_OUT_OF_RANGE: i32 = 15;
/// The mean movement is faster than the profile's speed ([`reprise_core::ProfileError::TooFast`]).
pub const REPRISE_ERR_TOO_FAST: i32 = 16;
/// The sub-tick rate is 0 or above what the profile allows ([`SubTickError::Rate`],
/// [`reprise_subticks_max_rate`]).
pub const REPRISE_ERR_RATE: i32 = 17;
/// A pointer argument is null.
pub const REPRISE_ERR_NULL: i32 = 40;
/// The state buffer is smaller than [`REPRISE_REPLAY_BYTES`] (or [`REPRISE_SUBTICKS_BYTES`]; a
/// header of another build).
pub const REPRISE_ERR_STATE_TOO_SMALL: i32 = 41;
/// The profile is invalid: joints outside 1-[`REPRISE_MAX_JOINTS`], a tick above 65535 us or 0,
/// more than 65535 ticks, or limits that [`RobotProfile::is_valid`] refuses.
pub const REPRISE_ERR_INVALID_PROFILE: i32 = 42;
/// The blob's shape is not one this build holds ([`reprise_shape_supported`]).
pub const REPRISE_ERR_UNSUPPORTED_SHAPE: i32 = 43;
/// The state was not written by a successful [`reprise_replay_init`] (or, for the sub-tick
/// calls, [`reprise_subticks_init`]).
pub const REPRISE_ERR_NOT_INITIALISED: i32 = 44;

// The C codes are the Rust ones (checked at compile time for every variant).
#[allow(clippy::indexing_slicing)] // constant indices below the length, in a constant
const _: () = {
    use reprise_core::ProfileError as P;
    use reprise_core::blob::Parameter;
    let codes = [
        (
            REPRISE_ERR_BAD_MAGIC,
            BlobError::BadMagic { found: [0; 4] }.code(),
        ),
        (
            REPRISE_ERR_UNKNOWN_VERSION,
            BlobError::UnknownVersion { found: 0 }.code(),
        ),
        (
            REPRISE_ERR_SHAPE_MISMATCH,
            BlobError::ShapeMismatch {
                joints: 0,
                basis: 0,
                expected_joints: 0,
                expected_basis: 0,
            }
            .code(),
        ),
        (
            REPRISE_ERR_BAD_CRC,
            BlobError::BadCrc {
                stored: 0,
                computed: 0,
            }
            .code(),
        ),
        (
            REPRISE_ERR_NON_FINITE,
            BlobError::NonFinite { offset: 0 }.code(),
        ),
        (
            REPRISE_ERR_TRUNCATED,
            BlobError::Truncated {
                len: 0,
                expected: 0,
            }
            .code(),
        ),
        (
            REPRISE_ERR_OVERSIZED,
            BlobError::Oversized {
                len: 0,
                expected: 0,
            }
            .code(),
        ),
        (
            REPRISE_ERR_INVALID_PARAMETER,
            BlobError::InvalidParameter(Parameter::Width).code(),
        ),
        (
            REPRISE_ERR_TICK_PERIOD,
            P::TickPeriod {
                blob_us: 0,
                profile_us: 0,
            }
            .code(),
        ),
        (
            REPRISE_ERR_TICK_COUNT,
            P::TickCount { ticks: 0, max: 0 }.code(),
        ),
        (
            REPRISE_ERR_POSITION_LIMITS,
            P::PositionLimits {
                joint: 0,
                min: 0.0,
                max: 0.0,
                profile_min: 0.0,
                profile_max: 0.0,
            }
            .code(),
        ),
        (
            REPRISE_ERR_VELOCITY_LIMIT,
            P::VelocityLimit {
                joint: 0,
                limit: 0.0,
                max: 0.0,
            }
            .code(),
        ),
        (
            REPRISE_ERR_OUT_OF_RANGE,
            P::OutOfRange {
                joint: 0,
                time_s: 0.0,
                position: 0.0,
                min: 0.0,
                max: 0.0,
                tolerance: 0.0,
            }
            .code(),
        ),
        (
            REPRISE_ERR_RATE,
            SubTickError::Rate { rate: 0, max: 0 }.code(),
        ),
        (
            REPRISE_ERR_TOO_FAST,
            P::TooFast {
                joint: 0,
                time_s: 0.0,
                speed: 0.0,
                max: 0.0,
            }
            .code(),
        ),
    ];
    let mut i = 0;
    while i < codes.len() {
        assert!(
            codes[i].0 == codes[i].1 as i32,
            "a C error code differs from the Rust one"
        );
        i += 1;
    }
};

/// One joint's limits in a [`RepriseProfile`].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RepriseJointLimits {
    /// Lowest position (rad).
    pub min: f32,
    /// Highest position (rad).
    pub max: f32,
    /// Largest speed (rad/s).
    pub max_speed: f32,
    /// Largest acceleration (rad/s²).
    pub max_acceleration: f32,
}

/// The robot profile the controller enforces ([`RobotProfile`]): written by the firmware, never
/// taken from a blob.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RepriseProfile {
    /// Joints, 1 to [`REPRISE_MAX_JOINTS`]; `limits` beyond them are not read.
    pub joints: u32,
    /// The control tick (us), 1 to 65535.
    pub tick_us: u32,
    /// The longest movement accepted (ticks), 1 to 65535.
    pub max_ticks: u32,
    /// How far (rad) the mean movement may leave the range and still be accepted (then clamped).
    pub range_tolerance: f32,
    /// Per joint limits.
    pub limits: [RepriseJointLimits; REPRISE_MAX_JOINTS],
}

/// One tick's command.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RepriseSetpoint {
    /// Joint positions (rad); the entries beyond `joints` are not written.
    pub position: [f32; REPRISE_MAX_JOINTS],
    /// Joint velocities (rad/s), the velocity feed-forward; the entries beyond `joints` are not
    /// written.
    pub velocity: [f32; REPRISE_MAX_JOINTS],
    /// Joints of the skill.
    pub joints: u32,
    /// 1 for a tick of the movement, 0 for a hold (before the start, after the end, or asked for).
    pub moving: u32,
}

/// What a loaded replay is.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RepriseInfo {
    /// Joints.
    pub joints: u32,
    /// Basis functions per joint.
    pub basis: u32,
    /// The control tick (us).
    pub tick_us: u32,
    /// Ticks of the movement.
    pub ticks: u32,
    /// The index of the next movement tick (`ticks` once the movement is over).
    pub next_tick: u32,
    /// 1 when the last command left every joint at rest.
    pub at_rest: u32,
    /// Setpoints per control tick: 1 for a replay ([`reprise_replay_info`]), the inner loop's
    /// rate for sub-ticks ([`reprise_subticks_info`]).
    pub rate: u32,
}

/// The caller-owned replay state: [`REPRISE_REPLAY_BYTES`] bytes, 8-byte aligned, written by
/// [`reprise_replay_init`]. Its contents are private.
#[repr(C)]
pub struct RepriseReplay {
    /// Private: written and read by this library only (public so that C can size the type).
    pub opaque: [u64; REPRISE_REPLAY_WORDS],
}

/// The caller-owned sub-tick state: [`REPRISE_SUBTICKS_BYTES`] bytes, 8-byte aligned, written by
/// [`reprise_subticks_init`]. Its contents are private.
#[repr(C)]
pub struct RepriseSubTicks {
    /// Private: written and read by this library only (public so that C can size the type).
    pub opaque: [u64; REPRISE_SUBTICKS_WORDS],
}

/// The first tag of a state written by a successful [`reprise_replay_init`]: the state starts
/// with `MAGIC + i` for the `i`-th shape built (the discriminant of [`AnyReplay`]), so that one
/// compare chain both refuses a state not initialised and finds the shape.
const MAGIC: u32 = 0x5250_5253; // "RPRS"
/// The first tag of a state written by a successful [`reprise_subticks_init`] (other tags: a
/// replay state handed to a sub-tick call, or the other way round, is not initialised for it).
const MAGIC_SUB: u32 = 0x5250_5355; // "RPSU"

macro_rules! shapes {
    ($($name:ident = ($j:literal, $b:literal, $i:literal)),* $(,)?) => {
        /// How many shapes this build holds.
        const SHAPES: u32 = [$($i),*].len() as u32;

        /// The replay of one blob, of any shape this build holds; its discriminant, the first
        /// four bytes of the caller's state, is the state's tag (`MAGIC + i`).
        #[allow(clippy::large_enum_variant)] // one value, in the caller's fixed-size buffer
        #[repr(u32)]
        enum AnyReplay {
            $($name(Replay<$j, $b>) = MAGIC + $i,)*
        }

        /// Whether this build holds the shape `joints` x `basis`.
        const fn holds(joints: usize, basis: usize) -> bool {
            $(if joints == $j && basis == $b { return true; })*
            false
        }

        impl AnyReplay {
            /// The tag of the first shape (the discriminants above).
            const FIRST_TAG: u32 = MAGIC;

            /// Decode `bytes` as a blob of `joints` x `basis` and check it against `profile`.
            fn load(
                bytes: &[u8],
                joints: usize,
                basis: usize,
                profile: &RepriseProfile,
            ) -> Result<Self, i32> {
                $(if joints == $j && basis == $b {
                    return load::<$j, $b>(bytes, profile).map(Self::$name);
                })*
                Err(REPRISE_ERR_UNSUPPORTED_SHAPE)
            }
        }

        /// The sub-tick replay of one blob, of any shape this build holds; its discriminant
        /// is the state's tag (`MAGIC_SUB + i`).
        #[allow(clippy::large_enum_variant)] // one value, in the caller's fixed-size buffer
        #[repr(u32)]
        enum AnySubTicks {
            $($name(SubTicks<$j, $b>) = MAGIC_SUB + $i,)*
        }

        impl AnySubTicks {
            /// The tag of the first shape (the discriminants above).
            const FIRST_TAG: u32 = MAGIC_SUB;

            /// Decode `bytes` as a blob of `joints` x `basis`, check it against `profile` and
            /// set it up at `rate` setpoints per tick.
            fn load(
                bytes: &[u8],
                joints: usize,
                basis: usize,
                profile: &RepriseProfile,
                rate: u16,
            ) -> Result<Self, i32> {
                $(if joints == $j && basis == $b {
                    return load_sub::<$j, $b>(bytes, profile, rate).map(Self::$name);
                })*
                Err(REPRISE_ERR_UNSUPPORTED_SHAPE)
            }
        }

        /// `$body` on the state behind `$buf` (a `*mut RepriseReplay` or `*mut
        /// RepriseSubTicks`, which the C call's caller promised is null or valid), with `$r`
        /// the replay of the shape its tag names (`$held::FIRST_TAG + i`, the discriminant of
        /// `$held`)
        /// and `$tick_us` the tick; [`REPRISE_ERR_NULL`] for a null `$buf` and
        /// [`REPRISE_ERR_NOT_INITIALISED`] for a tag of no shape. One compare chain on the tag
        /// both refuses a state not initialised and finds the shape: a range check of the tag
        /// before the match on the variant cost 1 to 3 more instructions per tick (`cargo xtask
        /// icount`).
        macro_rules! on_shape {
            ($buf:expr, $held:ident, |$r:ident, $tick_us:pat_param| $body:expr) => {
                match state::<_, $held>($buf) {
                    Err(code) => code,
                    Ok(buf) => {
                        // SAFETY: `buf` is non-null and points to the caller's buffer, whose
                        // first four bytes are initialised memory aligned for `u32`.
                        let tag = unsafe { buf.cast::<u32>().read() };
                        match tag {
                            $(t if t == $held::FIRST_TAG + $i => {
                                // SAFETY: a tag is written only by its buffer's init call, as
                                // the discriminant of a valid `State<$held>` (size and
                                // alignment checked at compile time), and cleared first by
                                // every later init call.
                                let state = unsafe { &mut *buf };
                                let $tick_us = state.tick_us;
                                // The variant the tag names: the compiler folds this match
                                // into the one on the tag.
                                #[allow(unreachable_patterns)]
                                match &mut state.replay {
                                    $held::$name($r) => $body,
                                    _ => REPRISE_ERR_NOT_INITIALISED,
                                }
                            })*
                            _ => REPRISE_ERR_NOT_INITIALISED,
                        }
                    }
                }
            };
        }
    };
}

include!(concat!(env!("OUT_DIR"), "/shapes.rs"));

const _: () = {
    // The tags of replays and of sub-ticks are disjoint, and 0 (a cleared state) is none of them.
    assert!(MAGIC > 0 && MAGIC + SHAPES <= MAGIC_SUB && MAGIC_SUB.checked_add(SHAPES).is_some());
    assert!(
        size_of::<State<AnyReplay>>() <= size_of::<RepriseReplay>(),
        "REPRISE_REPLAY_BYTES is too small for a shape built"
    );
    assert!(align_of::<State<AnyReplay>>() <= align_of::<RepriseReplay>());
    assert!(size_of::<RepriseReplay>() == REPRISE_REPLAY_BYTES);
    assert!(
        size_of::<State<AnySubTicks>>() <= size_of::<RepriseSubTicks>(),
        "REPRISE_SUBTICKS_BYTES is too small for a shape built"
    );
    assert!(align_of::<State<AnySubTicks>>() <= align_of::<RepriseSubTicks>());
    assert!(size_of::<RepriseSubTicks>() == REPRISE_SUBTICKS_BYTES);
    // Room for the largest shape whatever shapes a build holds (a header serves every build).
    assert!(
        size_of::<State<SubTicks<REPRISE_MAX_JOINTS, REPRISE_MAX_BASIS>>>()
            <= REPRISE_SUBTICKS_BYTES
    );
};

/// Decode `blob` (`blob_len` bytes), check it against `profile` and write the replay into
/// `replay` (`replay_size` bytes, at least [`REPRISE_REPLAY_BYTES`]).
///
/// Returns [`REPRISE_OK`], or the first error: a null pointer, a short state, an invalid profile,
/// the blob's decoding error (1-9: magic, version, joints other than the profile's, CRC, ...), a
/// shape this build does not hold, or the profile's refusal (11-16). On an error the state is
/// left not initialised (every other call refuses it): hold the robot where it is.
///
/// # Safety
/// Each pointer is null or valid: `replay` for `replay_size` bytes of writes, `blob` for
/// `blob_len` bytes of reads, `profile` for one [`RepriseProfile`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn reprise_replay_init(
    replay: *mut RepriseReplay,
    replay_size: usize,
    blob: *const u8,
    blob_len: usize,
    profile: *const RepriseProfile,
) -> i32 {
    // SAFETY: the caller's promises, passed on.
    unsafe {
        init(
            replay,
            replay_size,
            blob,
            blob_len,
            profile,
            AnyReplay::load,
        )
    }
}

/// Write the next setpoint into `out`: the next tick of the movement (`moving` = 1), limited to
/// the profile; after the last, the hold (`moving` = 0: the joints brake to rest within the
/// acceleration limit and stay there). Call it once per control tick.
///
/// Returns [`REPRISE_OK`], [`REPRISE_ERR_NULL`] or [`REPRISE_ERR_NOT_INITIALISED`].
///
/// # Safety
/// `replay` is null or points to a [`RepriseReplay`]; `out` is null or valid for writes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn reprise_replay_tick(
    replay: *mut RepriseReplay,
    out: *mut RepriseSetpoint,
) -> i32 {
    on_shape!(replay, AnyReplay, |r, _| tick_shape(r, out))
}

/// Write the hold into `out` (`moving` = 0): before the first tick the start posture, after a
/// tick the last position braked to rest within the acceleration limit. Call it once per control
/// tick to stop a movement early; [`reprise_replay_tick`] resumes it from where the joints stand.
///
/// Returns [`REPRISE_OK`], [`REPRISE_ERR_NULL`] or [`REPRISE_ERR_NOT_INITIALISED`].
///
/// # Safety
/// As [`reprise_replay_tick`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn reprise_replay_hold(
    replay: *mut RepriseReplay,
    out: *mut RepriseSetpoint,
) -> i32 {
    on_shape!(replay, AnyReplay, |r, _| hold_shape(r, out))
}

/// Write what the loaded replay is into `out`: shape, tick, ticks, progress.
///
/// Returns [`REPRISE_OK`], [`REPRISE_ERR_NULL`] or [`REPRISE_ERR_NOT_INITIALISED`].
///
/// # Safety
/// As [`reprise_replay_tick`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn reprise_replay_info(
    replay: *mut RepriseReplay,
    out: *mut RepriseInfo,
) -> i32 {
    on_shape!(replay, AnyReplay, |r, tick_us| {
        write_info(replay_info(r, tick_us), out)
    })
}

/// Decode `blob` (`blob_len` bytes), check it against `profile` and write into `subticks`
/// (`subticks_size` bytes, at least [`REPRISE_SUBTICKS_BYTES`]) its replay for an inner loop at
/// `rate` setpoints per control tick ([`SubTicks`]: the tick replay with the acceleration bound
/// divided by `rate`, its positions interpolated linearly over the `rate` sub-ticks; every
/// sub-tick setpoint keeps the profile's range, speed and acceleration at the inner period
/// `tick_us / rate`). At `rate` 1 the setpoints are [`reprise_replay_tick`]'s, bit for bit.
///
/// Returns [`REPRISE_OK`], or the first error: as [`reprise_replay_init`] (with
/// [`REPRISE_SUBTICKS_BYTES`] for the size), and [`REPRISE_ERR_RATE`] for a rate of 0 or above
/// [`reprise_subticks_max_rate`], checked before the profile's refusal (11-16).
///
/// # Safety
/// As [`reprise_replay_init`], `subticks` for `subticks_size` bytes of writes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn reprise_subticks_init(
    subticks: *mut RepriseSubTicks,
    subticks_size: usize,
    blob: *const u8,
    blob_len: usize,
    profile: *const RepriseProfile,
    rate: u32,
) -> i32 {
    let load = |bytes: &[u8], joints, basis, profile: &RepriseProfile| {
        // Above u16::MAX no profile allows it: the core's own refusal, with its code.
        let rate = u16::try_from(rate).map_err(|_| REPRISE_ERR_RATE)?;
        AnySubTicks::load(bytes, joints, basis, profile, rate)
    };
    // SAFETY: the caller's promises, passed on.
    unsafe { init(subticks, subticks_size, blob, blob_len, profile, load) }
}

/// Write the next sub-tick's setpoint into `out` (`moving` = 1), within the profile at the inner
/// rate; after the movement's last, the hold (`moving` = 0: the joints brake to rest within the
/// bounds and stay there). Call it once per inner period (`tick_us / rate`).
///
/// Returns [`REPRISE_OK`], [`REPRISE_ERR_NULL`] or [`REPRISE_ERR_NOT_INITIALISED`].
///
/// # Safety
/// `subticks` is null or points to a [`RepriseSubTicks`]; `out` is null or valid for writes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn reprise_subticks_next(
    subticks: *mut RepriseSubTicks,
    out: *mut RepriseSetpoint,
) -> i32 {
    on_shape!(subticks, AnySubTicks, |s, _| next_shape(s, out))
}

/// Write the hold's sub-tick into `out` (`moving` = 0): the control tick under way is finished,
/// then the joints brake to rest within the bounds at the inner rate and stay there. Call it once
/// per inner period to stop a movement early; [`reprise_subticks_next`] resumes it.
///
/// Returns [`REPRISE_OK`], [`REPRISE_ERR_NULL`] or [`REPRISE_ERR_NOT_INITIALISED`].
///
/// # Safety
/// As [`reprise_subticks_next`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn reprise_subticks_hold(
    subticks: *mut RepriseSubTicks,
    out: *mut RepriseSetpoint,
) -> i32 {
    on_shape!(subticks, AnySubTicks, |s, _| sub_hold_shape(s, out))
}

/// Write what the loaded sub-tick replay is into `out`: shape, control tick, ticks (control
/// ticks, not sub-ticks), the next control tick, whether at rest, and the rate.
///
/// Returns [`REPRISE_OK`], [`REPRISE_ERR_NULL`] or [`REPRISE_ERR_NOT_INITIALISED`].
///
/// # Safety
/// As [`reprise_subticks_next`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn reprise_subticks_info(
    subticks: *mut RepriseSubTicks,
    out: *mut RepriseInfo,
) -> i32 {
    on_shape!(subticks, AnySubTicks, |s, tick_us| {
        write_info(subticks_info(s, tick_us), out)
    })
}

/// Write into `rate` the largest sub-tick rate `profile` allows ([`SubTicks::max_rate`]: the
/// largest `m` for which the acceleration bound divided by `m` still makes a valid profile).
///
/// Returns [`REPRISE_OK`], [`REPRISE_ERR_NULL`] or [`REPRISE_ERR_INVALID_PROFILE`].
///
/// # Safety
/// `profile` is null or points to a [`RepriseProfile`]; `rate` is null or valid for writes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn reprise_subticks_max_rate(
    profile: *const RepriseProfile,
    rate: *mut u32,
) -> i32 {
    if profile.is_null() || rate.is_null() {
        return REPRISE_ERR_NULL;
    }
    // SAFETY: non-null, and points to a `RepriseProfile` (the caller's promise).
    let p = unsafe { &*profile };
    let max = match p.joints {
        1 => max_rate::<1>(p),
        2 => max_rate::<2>(p),
        3 => max_rate::<3>(p),
        4 => max_rate::<4>(p),
        5 => max_rate::<5>(p),
        6 => max_rate::<6>(p),
        7 => max_rate::<7>(p),
        8 => max_rate::<8>(p),
        _ => Err(REPRISE_ERR_INVALID_PROFILE),
    };
    match max {
        Ok(m) => {
            // SAFETY: non-null, and valid for writes (the caller's promise).
            unsafe { rate.write(u32::from(m)) };
            REPRISE_OK
        }
        Err(code) => code,
    }
}

/// 1 when this build decodes blobs of `joints` x `basis`, else 0.
#[unsafe(no_mangle)]
pub extern "C" fn reprise_shape_supported(joints: u32, basis: u32) -> i32 {
    i32::from(holds(joints as usize, basis as usize))
}

/// The length in bytes of a blob of `joints` x `basis` (`20 + 12 J + 4 J B`).
#[unsafe(no_mangle)]
pub extern "C" fn reprise_blob_len(joints: u32, basis: u32) -> usize {
    blob::encoded_len(joints as usize, basis as usize)
}

#[cfg(not(test))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    unsafe extern "C" {
        /// Defined nowhere: a firmware linked with `--gc-sections` fails to link, naming this
        /// symbol, when a panic path of the library survives optimisation.
        fn reprise_capi_panic_is_reachable() -> !;
    }
    // SAFETY: never defined, so never called: the link fails first.
    unsafe { reprise_capi_panic_is_reachable() }
}
