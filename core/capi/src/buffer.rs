//! The caller-owned buffers: what an initialised one holds ([`State`], behind its tag), the
//! pointer to it ([`state`]; the calls read its tag with `on_shape!`) and how an init call writes
//! it ([`init`]); the caller's output as a raw pointer ([`Out`]).

use super::*;

/// What the caller's buffer holds: the replay of one shape, whose first four bytes are its tag
/// (the discriminant of the `#[repr(u32)]` [`AnyReplay`] or [`AnySubTicks`], read alone before
/// anything else), then the tick.
#[repr(C)]
pub(crate) struct State<R> {
    pub(crate) replay: R,
    pub(crate) tick_us: u32,
}

/// A caller-owned buffer and the state it holds once initialised.
pub(crate) trait Buffer {
    /// The replay of any shape, first in the buffer.
    type Held;
}

impl Buffer for RepriseReplay {
    type Held = AnyReplay;
}

impl Buffer for RepriseSubTicks {
    type Held = AnySubTicks;
}

/// `buf` as a pointer to the state it holds, or [`REPRISE_ERR_NULL`] for a null pointer. The
/// tag, which says whether and with which shape its init call wrote it, is read by the calls
/// (`on_shape!`).
#[inline(always)]
pub(crate) fn state<S: Buffer<Held = H>, H>(buf: *mut S) -> Result<*mut State<H>, i32> {
    if buf.is_null() {
        Err(REPRISE_ERR_NULL)
    } else {
        Ok(buf.cast())
    }
}

/// A caller's output buffer: non-null and valid for writes, but perhaps not initialised, so it is
/// only ever written through raw pointers (a reference to uninitialised memory would be undefined
/// behaviour, even for plain numbers).
pub(crate) struct Out<T>(pub(crate) *mut T);

impl<T> Out<T> {
    /// The caller's `out`, or [`REPRISE_ERR_NULL`] for a null pointer.
    ///
    /// The C calls' promise: `out` is null or valid for writes of a `T`.
    #[inline(always)]
    pub(crate) fn new(out: *mut T) -> Result<Self, i32> {
        if out.is_null() {
            Err(REPRISE_ERR_NULL)
        } else {
            Ok(Self(out))
        }
    }
}

/// The checks and the write shared by the init calls: null pointers, the buffer's size, the
/// profile's joints and the blob's shape, then `load(bytes, joints, basis, profile)`; on success
/// the state with its tag.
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
    // clear the tag first (0 is no tag), so that a refused blob leaves the state not initialised.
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
                replay: r,
                tick_us: profile.tick_us,
            };
            // SAFETY: `buf` is valid for `size_of::<S>()` bytes of writes, which hold a
            // `State<S::Held>` with its alignment (checked at compile time).
            unsafe { buf.cast::<State<S::Held>>().write(state) };
            REPRISE_OK
        }
        Err(code) => code,
    }
}
