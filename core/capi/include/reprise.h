/*
 * reprise.h: the C interface of reprise-core (docs/firmware.md, "Link it from C").
 *
 * Decode and check a skill blob against the robot profile the firmware gives, then call
 * reprise_replay_tick once per control tick for the next setpoint, limited to that profile; or,
 * for a position loop at an integer multiple of the tick, reprise_subticks_next once per inner
 * period. The state is caller-owned (REPRISE_REPLAY_BYTES, REPRISE_SUBTICKS_BYTES, no malloc);
 * every call returns REPRISE_OK or an error code: 1-9 the blob's decoding, 11-16 the profile's
 * refusal, 17 a sub-tick rate the profile does not allow (the Rust core's codes), 40-44 this
 * interface's own.
 */

#ifndef REPRISE_H
#define REPRISE_H

/* Generated from core/capi/src/lib.rs by `cargo xtask capi` (cbindgen): do not edit. */

#include <stddef.h>
#include <stdint.h>

// The most joints a profile or a setpoint holds.
#define REPRISE_MAX_JOINTS 8

// The most basis functions per joint a blob of this interface has.
#define REPRISE_MAX_BASIS 16

// The size of [`RepriseReplay`] in bytes: room for the replay state of the largest shape
// ([`REPRISE_MAX_JOINTS`] x [`REPRISE_MAX_BASIS`]), whatever shapes a build holds.
#define REPRISE_REPLAY_BYTES 2688

// [`REPRISE_REPLAY_BYTES`] in 8-byte words.
#define REPRISE_REPLAY_WORDS 336

// The size of [`RepriseSubTicks`] in bytes: room for the sub-tick state of the largest shape
// ([`REPRISE_MAX_JOINTS`] x [`REPRISE_MAX_BASIS`]), whatever shapes a build holds.
#define REPRISE_SUBTICKS_BYTES 2824

// [`REPRISE_SUBTICKS_BYTES`] in 8-byte words.
#define REPRISE_SUBTICKS_WORDS 353

// Success.
#define REPRISE_OK 0

// The blob does not start with `RPRS` ([`BlobError::BadMagic`]).
#define REPRISE_ERR_BAD_MAGIC 1

// The blob's format version is unknown ([`BlobError::UnknownVersion`]).
#define REPRISE_ERR_UNKNOWN_VERSION 2

// The blob's joints differ from the profile's ([`BlobError::ShapeMismatch`]).
#define REPRISE_ERR_SHAPE_MISMATCH 3

// The blob's CRC is wrong ([`BlobError::BadCrc`]).
#define REPRISE_ERR_BAD_CRC 4

// A float of the blob is not finite ([`BlobError::NonFinite`]).
#define REPRISE_ERR_NON_FINITE 5

// The blob is shorter than its shape requires ([`BlobError::Truncated`]).
#define REPRISE_ERR_TRUNCATED 6

// The blob is longer than its shape requires ([`BlobError::Oversized`]).
#define REPRISE_ERR_OVERSIZED 7

// A parameter of the blob is out of range ([`BlobError::InvalidParameter`]).
#define REPRISE_ERR_INVALID_PARAMETER 8

// The blob's tick differs from the profile's ([`reprise_core::ProfileError::TickPeriod`]).
#define REPRISE_ERR_TICK_PERIOD 11

// The blob has more ticks than the profile accepts ([`reprise_core::ProfileError::TickCount`]).
#define REPRISE_ERR_TICK_COUNT 12

// The blob's position limits exceed the profile's
// ([`reprise_core::ProfileError::PositionLimits`]).
#define REPRISE_ERR_POSITION_LIMITS 13

// The blob's velocity limits exceed the profile's
// ([`reprise_core::ProfileError::VelocityLimit`]).
#define REPRISE_ERR_VELOCITY_LIMIT 14

// The mean movement leaves the profile's range ([`reprise_core::ProfileError::OutOfRange`]).
#define REPRISE_ERR_OUT_OF_RANGE 15

// The mean movement is faster than the profile's speed ([`reprise_core::ProfileError::TooFast`]).
#define REPRISE_ERR_TOO_FAST 16

// The sub-tick rate is 0 or above what the profile allows ([`SubTickError::Rate`],
// [`reprise_subticks_max_rate`]).
#define REPRISE_ERR_RATE 17

// A pointer argument is null.
#define REPRISE_ERR_NULL 40

// The state buffer is smaller than [`REPRISE_REPLAY_BYTES`] (or [`REPRISE_SUBTICKS_BYTES`]; a
// header of another build).
#define REPRISE_ERR_STATE_TOO_SMALL 41

// The profile is invalid: joints outside 1-[`REPRISE_MAX_JOINTS`], a tick above 65535 us or 0,
// more than 65535 ticks, or limits that [`RobotProfile::is_valid`] refuses.
#define REPRISE_ERR_INVALID_PROFILE 42

// The blob's shape is not one this build holds ([`reprise_shape_supported`]).
#define REPRISE_ERR_UNSUPPORTED_SHAPE 43

// The state was not written by a successful [`reprise_replay_init`] (or, for the sub-tick
// calls, [`reprise_subticks_init`]).
#define REPRISE_ERR_NOT_INITIALISED 44

// The caller-owned replay state: [`REPRISE_REPLAY_BYTES`] bytes, 8-byte aligned, written by
// [`reprise_replay_init`]. Its contents are private.
typedef struct reprise_replay_t {
  // Private: written and read by this library only (public so that C can size the type).
  uint64_t opaque[REPRISE_REPLAY_WORDS];
} reprise_replay_t;

// One joint's limits in a [`RepriseProfile`].
typedef struct reprise_joint_limits_t {
  // Lowest position (rad).
  float min;
  // Highest position (rad).
  float max;
  // Largest speed (rad/s).
  float max_speed;
  // Largest acceleration (rad/s²).
  float max_acceleration;
} reprise_joint_limits_t;

// The robot profile the controller enforces ([`RobotProfile`]): written by the firmware, never
// taken from a blob.
typedef struct reprise_profile_t {
  // Joints, 1 to [`REPRISE_MAX_JOINTS`]; `limits` beyond them are not read.
  uint32_t joints;
  // The control tick (us), 1 to 65535.
  uint32_t tick_us;
  // The longest movement accepted (ticks), 1 to 65535.
  uint32_t max_ticks;
  // How far (rad) the mean movement may leave the range and still be accepted (then clamped).
  float range_tolerance;
  // Per joint limits.
  struct reprise_joint_limits_t limits[REPRISE_MAX_JOINTS];
} reprise_profile_t;

// One tick's command.
typedef struct reprise_setpoint_t {
  // Joint positions (rad); the entries beyond `joints` are not written.
  float position[REPRISE_MAX_JOINTS];
  // Joint velocities (rad/s), the velocity feed-forward; the entries beyond `joints` are not
  // written.
  float velocity[REPRISE_MAX_JOINTS];
  // Joints of the skill.
  uint32_t joints;
  // 1 for a tick of the movement, 0 for a hold (before the start, after the end, or asked for).
  uint32_t moving;
} reprise_setpoint_t;

// What a loaded replay is.
typedef struct reprise_info_t {
  // Joints.
  uint32_t joints;
  // Basis functions per joint.
  uint32_t basis;
  // The control tick (us).
  uint32_t tick_us;
  // Ticks of the movement.
  uint32_t ticks;
  // The index of the next movement tick (`ticks` once the movement is over).
  uint32_t next_tick;
  // 1 when the last command left every joint at rest.
  uint32_t at_rest;
  // Setpoints per control tick: 1 for a replay ([`reprise_replay_info`]), the inner loop's
  // rate for sub-ticks ([`reprise_subticks_info`]).
  uint32_t rate;
} reprise_info_t;

// The caller-owned sub-tick state: [`REPRISE_SUBTICKS_BYTES`] bytes, 8-byte aligned, written by
// [`reprise_subticks_init`]. Its contents are private.
typedef struct reprise_subticks_t {
  // Private: written and read by this library only (public so that C can size the type).
  uint64_t opaque[REPRISE_SUBTICKS_WORDS];
} reprise_subticks_t;

#ifdef __cplusplus
extern "C" {
#endif // __cplusplus

// Decode `blob` (`blob_len` bytes), check it against `profile` and write the replay into
// `replay` (`replay_size` bytes, at least [`REPRISE_REPLAY_BYTES`]).
//
// Returns [`REPRISE_OK`], or the first error: a null pointer, a short state, an invalid profile,
// the blob's decoding error (1-9: magic, version, joints other than the profile's, CRC, ...), a
// shape this build does not hold, or the profile's refusal (11-16). On an error the state is
// left not initialised (every other call refuses it): hold the robot where it is.
//
// # Safety
// Each pointer is null or valid: `replay` for `replay_size` bytes of writes, `blob` for
// `blob_len` bytes of reads, `profile` for one [`RepriseProfile`].
int32_t reprise_replay_init(struct reprise_replay_t *replay,
                            size_t replay_size,
                            const uint8_t *blob,
                            size_t blob_len,
                            const struct reprise_profile_t *profile);

// Write the next setpoint into `out`: the next tick of the movement (`moving` = 1), limited to
// the profile; after the last, the hold (`moving` = 0: the joints brake to rest within the
// acceleration limit and stay there). Call it once per control tick.
//
// Returns [`REPRISE_OK`], [`REPRISE_ERR_NULL`] or [`REPRISE_ERR_NOT_INITIALISED`].
//
// # Safety
// `replay` is null or points to a [`RepriseReplay`]; `out` is null or valid for writes.
int32_t reprise_replay_tick(struct reprise_replay_t *replay, struct reprise_setpoint_t *out);

// Write the hold into `out` (`moving` = 0): before the first tick the start posture, after a
// tick the last position braked to rest within the acceleration limit. Call it once per control
// tick to stop a movement early; [`reprise_replay_tick`] resumes it from where the joints stand.
//
// Returns [`REPRISE_OK`], [`REPRISE_ERR_NULL`] or [`REPRISE_ERR_NOT_INITIALISED`].
//
// # Safety
// As [`reprise_replay_tick`].
int32_t reprise_replay_hold(struct reprise_replay_t *replay, struct reprise_setpoint_t *out);

// Write what the loaded replay is into `out`: shape, tick, ticks, progress.
//
// Returns [`REPRISE_OK`], [`REPRISE_ERR_NULL`] or [`REPRISE_ERR_NOT_INITIALISED`].
//
// # Safety
// As [`reprise_replay_tick`].
int32_t reprise_replay_info(struct reprise_replay_t *replay, struct reprise_info_t *out);

// Decode `blob` (`blob_len` bytes), check it against `profile` and write into `subticks`
// (`subticks_size` bytes, at least [`REPRISE_SUBTICKS_BYTES`]) its replay for an inner loop at
// `rate` setpoints per control tick ([`SubTicks`]: the tick replay with the acceleration bound
// divided by `rate`, its positions interpolated linearly over the `rate` sub-ticks; every
// sub-tick setpoint keeps the profile's range, speed and acceleration at the inner period
// `tick_us / rate`). At `rate` 1 the setpoints are [`reprise_replay_tick`]'s, bit for bit.
//
// Returns [`REPRISE_OK`], or the first error: as [`reprise_replay_init`] (with
// [`REPRISE_SUBTICKS_BYTES`] for the size), and [`REPRISE_ERR_RATE`] for a rate of 0 or above
// [`reprise_subticks_max_rate`], checked before the profile's refusal (11-16).
//
// # Safety
// As [`reprise_replay_init`], `subticks` for `subticks_size` bytes of writes.
int32_t reprise_subticks_init(struct reprise_subticks_t *subticks,
                              size_t subticks_size,
                              const uint8_t *blob,
                              size_t blob_len,
                              const struct reprise_profile_t *profile,
                              uint32_t rate);

// Write the next sub-tick's setpoint into `out` (`moving` = 1), within the profile at the inner
// rate; after the movement's last, the hold (`moving` = 0: the joints brake to rest within the
// bounds and stay there). Call it once per inner period (`tick_us / rate`).
//
// Returns [`REPRISE_OK`], [`REPRISE_ERR_NULL`] or [`REPRISE_ERR_NOT_INITIALISED`].
//
// # Safety
// `subticks` is null or points to a [`RepriseSubTicks`]; `out` is null or valid for writes.
int32_t reprise_subticks_next(struct reprise_subticks_t *subticks, struct reprise_setpoint_t *out);

// Write the hold's sub-tick into `out` (`moving` = 0): the control tick under way is finished,
// then the joints brake to rest within the bounds at the inner rate and stay there. Call it once
// per inner period to stop a movement early; [`reprise_subticks_next`] resumes it.
//
// Returns [`REPRISE_OK`], [`REPRISE_ERR_NULL`] or [`REPRISE_ERR_NOT_INITIALISED`].
//
// # Safety
// As [`reprise_subticks_next`].
int32_t reprise_subticks_hold(struct reprise_subticks_t *subticks, struct reprise_setpoint_t *out);

// Write what the loaded sub-tick replay is into `out`: shape, control tick, ticks (control
// ticks, not sub-ticks), the next control tick, whether at rest, and the rate.
//
// Returns [`REPRISE_OK`], [`REPRISE_ERR_NULL`] or [`REPRISE_ERR_NOT_INITIALISED`].
//
// # Safety
// As [`reprise_subticks_next`].
int32_t reprise_subticks_info(struct reprise_subticks_t *subticks, struct reprise_info_t *out);

// Write into `rate` the largest sub-tick rate `profile` allows ([`SubTicks::max_rate`]: the
// largest `m` for which the acceleration bound divided by `m` still makes a valid profile).
//
// Returns [`REPRISE_OK`], [`REPRISE_ERR_NULL`] or [`REPRISE_ERR_INVALID_PROFILE`].
//
// # Safety
// `profile` is null or points to a [`RepriseProfile`]; `rate` is null or valid for writes.
int32_t reprise_subticks_max_rate(const struct reprise_profile_t *profile, uint32_t *rate);

// 1 when this build decodes blobs of `joints` x `basis`, else 0.
int32_t reprise_shape_supported(uint32_t joints, uint32_t basis);

// The length in bytes of a blob of `joints` x `basis` (`20 + 12 J + 4 J B`).
size_t reprise_blob_len(uint32_t joints, uint32_t basis);

#ifdef __cplusplus
}  // extern "C"
#endif  // __cplusplus

#endif  /* REPRISE_H */
