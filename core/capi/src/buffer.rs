//! The caller-owned buffers: what an initialised one holds ([`State`], behind a marker), how a
//! call finds it ([`state`], [`with_state`]) and how an init call writes it ([`init`]); the
//! caller's output as a raw pointer ([`Out`]).

use super::*;

/// What the caller's buffer holds: the marker first (read alone before anything else), then the
/// replay and the tick.
#[repr(C)]
pub(crate) struct State<R> {
    pub(crate) magic: u32,
    pub(crate) tick_us: u32,
    pub(crate) replay: R,
}

/// A caller-owned buffer and the state it holds once initialised.
pub(crate) trait Buffer {
    /// The state written into the buffer after [`State`]'s marker.
    type Held;
    /// The marker of an initialised buffer.
    const MAGIC: u32;
}

impl Buffer for RepriseReplay {
    type Held = AnyReplay;
    const MAGIC: u32 = MAGIC;
}

impl Buffer for RepriseSubTicks {
    type Held = AnySubTicks;
    const MAGIC: u32 = MAGIC_SUB;
}

/// The state behind `buf`, if its init call wrote it.
///
/// # Safety
/// `buf` is null or points to an `S` valid for reads and writes.
pub(crate) unsafe fn state<'a, S: Buffer>(buf: *mut S) -> Result<&'a mut State<S::Held>, i32> {
    if buf.is_null() {
        return Err(REPRISE_ERR_NULL);
    }
    // SAFETY: `buf` is non-null and points to an `S` (the caller's promise), a `[u64; _]`
    // whose first four bytes are initialised memory aligned for `u32`.
    let magic = unsafe { buf.cast::<u32>().read() };
    if magic != S::MAGIC {
        return Err(REPRISE_ERR_NOT_INITIALISED);
    }
    // SAFETY: the marker is written only by the buffer's init call, together with a valid
    // `State<S::Held>` (size and alignment checked at compile time), and cleared first by every
    // later init call.
    Ok(unsafe { &mut *buf.cast::<State<S::Held>>() })
}

/// Run `f` on the state behind `buf` and the caller's `out`: [`REPRISE_OK`], or
/// [`REPRISE_ERR_NULL`] for a null pointer and [`REPRISE_ERR_NOT_INITIALISED`] for a state that
/// its init call did not write, without calling `f`.
///
/// # Safety
/// `buf` is null or points to an `S`; `out` is null or valid for reads and writes of a `T`.
#[inline(always)]
pub(crate) unsafe fn with_state<S: Buffer, T>(
    buf: *mut S,
    out: *mut T,
    f: impl FnOnce(&mut State<S::Held>, Out<T>),
) -> i32 {
    if out.is_null() {
        return REPRISE_ERR_NULL;
    }
    // SAFETY: the caller's promise on `buf`.
    match unsafe { state(buf) } {
        Ok(s) => {
            f(s, Out(out));
            REPRISE_OK
        }
        Err(code) => code,
    }
}

/// A caller's output buffer: non-null and valid for writes, but perhaps not initialised, so it is
/// only ever written through raw pointers (a reference to uninitialised memory would be undefined
/// behaviour, even for plain numbers).
pub(crate) struct Out<T>(pub(crate) *mut T);

/// The checks and the write shared by the init calls: null pointers, the buffer's size, the
/// profile's joints and the blob's shape, then `load(bytes, joints, basis, profile)`; on success
/// the state with its marker.
///
/// # Safety
/// As [`reprise_replay_init`], for a buffer `S`.
pub(crate) unsafe fn init<S: Buffer>(
    buf: *mut S,
    buf_size: usize,
    blob: *const u8,
    blob_len: usize,
    profile: *const RepriseProfile,
    load: impl FnOnce(&[u8], usize, usize, &RepriseProfile) -> Result<S::Held, i32>,
) -> i32 {
    if buf.is_null() || blob.is_null() || profile.is_null() {
        return REPRISE_ERR_NULL;
    }
    if buf_size < size_of::<S>() {
        return REPRISE_ERR_STATE_TOO_SMALL;
    }
    // SAFETY: non-null, and at least four bytes long (every `S` is, checked at compile time):
    // clear the marker first, so that a refused blob leaves the state not initialised.
    unsafe { buf.cast::<u32>().write(0) };
    // SAFETY: non-null, and valid for `blob_len` bytes (the caller's promise).
    let bytes = unsafe { core::slice::from_raw_parts(blob, blob_len) };
    // SAFETY: non-null, and points to a `RepriseProfile` (the caller's promise).
    let profile = unsafe { &*profile };
    let joints = profile.joints as usize;
    if !(1..=REPRISE_MAX_JOINTS).contains(&joints) {
        return REPRISE_ERR_INVALID_PROFILE;
    }
    let basis = bytes.get(6).map_or(0, |&b| usize::from(b));
    let shape_ok = bytes.get(5).is_some_and(|&j| usize::from(j) == joints) && holds(joints, basis);
    let loaded = if shape_ok {
        load(bytes, joints, basis, profile)
    } else {
        Err(header_error(bytes, joints))
    };
    match loaded {
        Ok(r) => {
            let state = State {
                magic: S::MAGIC,
                tick_us: profile.tick_us,
                replay: r,
            };
            // SAFETY: `buf` is valid for `size_of::<S>()` bytes of writes, which hold a
            // `State<S::Held>` with its alignment (checked at compile time).
            unsafe { buf.cast::<State<S::Held>>().write(state) };
            REPRISE_OK
        }
        Err(code) => code,
    }
}
