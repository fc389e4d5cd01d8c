//! The code of one shape (`J` joints x `B` basis functions) that the C calls dispatch to: the
//! caller's profile as the core's, loading a blob into a replay or sub-ticks, one tick, one
//! sub-tick and the holds, and the copy of a setpoint into the caller's `RepriseSetpoint`.

use super::*;

/// The core's profile of `J` joints from the caller's, validated.
pub(crate) fn profile<const J: usize>(p: &RepriseProfile) -> Result<RobotProfile<f32, J>, i32> {
    let bad = REPRISE_ERR_INVALID_PROFILE;
    let tick_us = u16::try_from(p.tick_us).map_err(|_| bad)?;
    let max_ticks = u16::try_from(p.max_ticks).map_err(|_| bad)?;
    let mut out = RobotProfile {
        position_limits: [[0.0; 2]; J],
        max_speed: [0.0; J],
        max_acceleration: [0.0; J],
        range_tolerance: p.range_tolerance,
        tick_us,
        max_ticks,
    };
    for (j, l) in p.limits.iter().take(J).enumerate() {
        if let (Some(range), Some(v), Some(a)) = (
            out.position_limits.get_mut(j),
            out.max_speed.get_mut(j),
            out.max_acceleration.get_mut(j),
        ) {
            *range = [l.min, l.max];
            *v = l.max_speed;
            *a = l.max_acceleration;
        }
    }
    if out.is_valid() { Ok(out) } else { Err(bad) }
}

pub(crate) fn load_sub<const J: usize, const B: usize>(
    bytes: &[u8],
    p: &RepriseProfile,
    rate: u16,
) -> Result<SubTicks<J, B>, i32> {
    let profile = profile::<J>(p)?;
    let skill: SkillBlob<J, B> = blob::decode(bytes).map_err(|e| i32::from(e.code()))?;
    SubTicks::new(&skill, &profile, rate).map_err(|e| i32::from(e.code()))
}

/// One sub-tick of one shape into the caller's `out` (not inlined, as [`tick_shape`]):
/// [`REPRISE_OK`], or [`REPRISE_ERR_NULL`] for a null `out`.
#[inline(never)]
pub(crate) fn next_shape<const J: usize, const B: usize>(
    s: &mut SubTicks<J, B>,
    out: *mut RepriseSetpoint,
) -> i32 {
    let Ok(out) = Out::new(out) else {
        return REPRISE_ERR_NULL;
    };
    match s.next() {
        Some(sp) => write_setpoint(&sp, 1, out),
        None => sub_hold_shape(s, out.0),
    }
}

/// The sub-tick hold of one shape, as [`next_shape`].
#[cold]
#[inline(never)]
pub(crate) fn sub_hold_shape<const J: usize, const B: usize>(
    s: &mut SubTicks<J, B>,
    out: *mut RepriseSetpoint,
) -> i32 {
    match Out::new(out) {
        Ok(out) => write_setpoint(&s.hold(), 0, out),
        Err(code) => code,
    }
}

pub(crate) fn load<const J: usize, const B: usize>(
    bytes: &[u8],
    p: &RepriseProfile,
) -> Result<Replay<J, B>, i32> {
    let profile = profile::<J>(p)?;
    let skill: SkillBlob<J, B> = blob::decode(bytes).map_err(|e| i32::from(e.code()))?;
    Replay::new(&skill, &profile).map_err(|e| i32::from(e.code()))
}

/// One tick of one shape into the caller's `out`: [`REPRISE_OK`], or [`REPRISE_ERR_NULL`] for a
/// null `out`. Not inlined: each shape's tick is then compiled as it would be alone (inlined into
/// the dispatch over every shape it cost 27 more instructions per tick of the pusher, `cargo
/// xtask icount`). It checks `out` itself so that its return code is not a constant: the C call
/// then ends in a jump to it (a tail call) instead of a call, a constant and a return.
#[inline(never)]
pub(crate) fn tick_shape<const J: usize, const B: usize>(
    r: &mut Replay<J, B>,
    out: *mut RepriseSetpoint,
) -> i32 {
    let Ok(out) = Out::new(out) else {
        return REPRISE_ERR_NULL;
    };
    match r.tick() {
        Some(sp) => write_setpoint(&sp, 1, out),
        None => hold_shape(r, out.0),
    }
}

/// The hold of one shape, as [`tick_shape`]: once per tick after the movement, kept out of the
/// tick's code.
#[cold]
#[inline(never)]
pub(crate) fn hold_shape<const J: usize, const B: usize>(
    r: &mut Replay<J, B>,
    out: *mut RepriseSetpoint,
) -> i32 {
    match Out::new(out) {
        Ok(out) => write_setpoint(&r.hold(), 0, out),
        Err(code) => code,
    }
}

/// Copy the `J` joints of `sp` into `out` (the entries beyond them are not written: a controller
/// reads `joints` of them); [`REPRISE_OK`].
#[inline(always)]
pub(crate) fn write_setpoint<const J: usize>(
    sp: &Setpoint<J>,
    moving: u32,
    out: Out<RepriseSetpoint>,
) -> i32 {
    const { assert!(J <= REPRISE_MAX_JOINTS) };
    let p = out.0;
    // SAFETY: `Out` is non-null and valid for writes of a `RepriseSetpoint`; every write is
    // through a raw pointer into it (`&raw mut` makes no reference), at an index below `J`, at
    // most `REPRISE_MAX_JOINTS` (asserted above), the length of its arrays.
    unsafe {
        let position = (&raw mut (*p).position).cast::<f32>();
        let velocity = (&raw mut (*p).velocity).cast::<f32>();
        for (j, (x, v)) in sp.position.iter().zip(&sp.velocity).enumerate() {
            position.add(j).write(*x);
            velocity.add(j).write(*v);
        }
        (&raw mut (*p).joints).write(J as u32);
        (&raw mut (*p).moving).write(moving);
    }
    REPRISE_OK
}

/// What the replay `r` of one shape is, with the tick `tick_us` of its state.
pub(crate) fn replay_info<const J: usize, const B: usize>(
    r: &Replay<J, B>,
    tick_us: u32,
) -> RepriseInfo {
    info::<J, B>(tick_us, r.ticks(), r.next_tick(), r.at_rest(), 1)
}

/// What the sub-tick replay `s` of one shape is, with the tick `tick_us` of its state.
pub(crate) fn subticks_info<const J: usize, const B: usize>(
    s: &SubTicks<J, B>,
    tick_us: u32,
) -> RepriseInfo {
    info::<J, B>(tick_us, s.ticks(), s.next_tick(), s.at_rest(), s.rate())
}

/// The info of a replay of `J` x `B` (a tick replay's `rate` is 1).
fn info<const J: usize, const B: usize>(
    tick_us: u32,
    ticks: u16,
    next_tick: u16,
    at_rest: bool,
    rate: u16,
) -> RepriseInfo {
    RepriseInfo {
        joints: J as u32,
        basis: B as u32,
        tick_us,
        ticks: u32::from(ticks),
        next_tick: u32::from(next_tick),
        at_rest: u32::from(at_rest),
        rate: u32::from(rate),
    }
}

/// Write `info` into the caller's `out`: [`REPRISE_OK`], or [`REPRISE_ERR_NULL`] for a null `out`.
pub(crate) fn write_info(info: RepriseInfo, out: *mut RepriseInfo) -> i32 {
    let Ok(out) = Out::new(out) else {
        return REPRISE_ERR_NULL;
    };
    // SAFETY: `Out` is non-null and valid for writes of a `RepriseInfo`.
    unsafe { out.0.write(info) };
    REPRISE_OK
}

/// The error of a blob that no shape of this build decodes: the core's own (a short header, the
/// magic, the version), a joint count other than the profile's, or a shape not built.
pub(crate) fn header_error(bytes: &[u8], joints: usize) -> i32 {
    // The core's decoder checks the header before the shape: any shape gives the same errors.
    match blob::decode::<1, 2>(bytes) {
        Err(e @ (BlobError::Truncated { .. } | BlobError::BadMagic { .. }))
        | Err(e @ BlobError::UnknownVersion { .. }) => i32::from(e.code()),
        _ => match bytes.get(5) {
            Some(&j) if usize::from(j) != joints => REPRISE_ERR_SHAPE_MISMATCH,
            _ => REPRISE_ERR_UNSUPPORTED_SHAPE,
        },
    }
}

/// [`SubTicks::max_rate`] of the caller's profile of `J` joints (it does not depend on the basis).
pub(crate) fn max_rate<const J: usize>(p: &RepriseProfile) -> Result<u16, i32> {
    const { assert!(J <= REPRISE_MAX_JOINTS) };
    profile::<J>(p).map(|p| SubTicks::<J, 2>::max_rate(&p))
}
