//! The compact binary skill blob that a microcontroller keeps in flash.
//!
//! A blob holds everything the replay of one skill's mean movement needs, and nothing else: the
//! shapes, the basis width, the control tick, the joint limits and the mean weights `mu_w` (the
//! covariance stays on the host). All numbers are little-endian; floats are IEEE-754 `f32`.
//!
//! | offset | size | field | meaning |
//! |---|---|---|---|
//! | 0 | 4 | `magic` | the bytes `RPRS` |
//! | 4 | 1 | `version` | [`VERSION`] (= 1) |
//! | 5 | 1 | `joints` | `J` |
//! | 6 | 1 | `basis` | `B` (centres at `b / (B - 1)`, see [`crate::basis`]) |
//! | 7 | 1 | `reserved` | 0 |
//! | 8 | 4 | `width` | basis width `h` in phase units, `f32` |
//! | 12 | 2 | `tick_us` | control period in microseconds, `u16` |
//! | 14 | 2 | `ticks` | ticks `N` of the movement, `u16`; duration `T = N * tick` |
//! | 16 | 8 J | `position_limits` | per joint: minimum, maximum (rad), `f32` each |
//! | 16 + 8 J | 4 J | `velocity_limits` | per joint: maximum speed (rad/s), `f32` |
//! | 16 + 12 J | 4 J B | `weights` | mean weights, joint-major: `w[j B + b]`, `f32` |
//! | 16 + 12 J + 4 J B | 4 | `crc` | CRC-32 (IEEE) of every byte before it |
//!
//! The length is `20 + 12 J + 4 J B` bytes: 128 for 3 joints and 6 basis functions
//! ([`encoded_len`]). A table of waypoints at the tick rate would take 1250 x 3 x 4 = 15 000 bytes.
//!
//! [`decode`] never panics, allocates or reads out of bounds, whatever the bytes. It checks, in this
//! order, and reports each failure with its own [`BlobError`] variant: the presence of the 8-byte
//! header (else [`BlobError::Truncated`] with the full length expected, 128 bytes for 3 x 6), the magic, the version, the shapes against the decoder's
//! `J` and `B`, the exact length (truncated or oversized), the CRC, that every float is finite, and
//! that every parameter is in range ([`BlobError::InvalidParameter`]). Any one flipped bit of a valid
//! blob is therefore rejected: in the magic, version or shape bytes by those checks, anywhere else by
//! the CRC (CRC-32 detects every error of up to three bits in messages this short).
//!
//! # Example
//! ```
//! use reprise_core::blob::{decode, encoded_len, SkillBlob};
//! let blob = SkillBlob::<3, 6>::new(0.2, 4000, 1250, [[-3.0, 3.0]; 3], [4.0; 3], [[0.1; 6]; 3]).unwrap();
//! let mut buf = [0u8; encoded_len(3, 6)];
//! let n = blob.encode(&mut buf).unwrap();
//! assert_eq!(n, 128);
//! assert_eq!(decode::<3, 6>(&buf), Ok(blob));
//! ```

use crate::crc32::crc32;

/// The first four bytes of every blob.
pub const MAGIC: [u8; 4] = *b"RPRS";
/// The format version this decoder reads and this encoder writes.
pub const VERSION: u8 = 1;
/// Bytes before the per-joint fields.
pub const HEADER_LEN: usize = 16;
/// The smallest basis width accepted. Below it the tick evaluator's unnormalised Gaussians
/// (`crate::tick`) would leave the `f32` range; the default width for `B = 6` is 0.2.
pub const MIN_WIDTH: f32 = 0.125;
/// The largest basis width accepted (wider functions carry no shape any more).
pub const MAX_WIDTH: f32 = 10.0;

/// The length of a blob with `joints` joints and `basis` basis functions per joint.
pub const fn encoded_len(joints: usize, basis: usize) -> usize {
    HEADER_LEN + 12 * joints + 4 * joints * basis + 4
}

/// Which blob parameter is out of range ([`BlobError::InvalidParameter`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Parameter {
    /// The reserved byte is not 0.
    Reserved,
    /// The basis width is outside `[MIN_WIDTH, MAX_WIDTH]`.
    Width,
    /// The tick period is 0.
    TickPeriod,
    /// The tick count is 0.
    TickCount,
    /// A joint's minimum position is above its maximum.
    PositionLimits,
    /// A joint's velocity limit is not positive.
    VelocityLimit,
    /// A weight's magnitude exceeds `1e6`: such a movement is no skill, and the tick evaluator's
    /// sums could overflow `f32`.
    Weight,
}

/// Why a blob was rejected, or could not be written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BlobError {
    /// The first four bytes are not [`MAGIC`].
    BadMagic {
        /// The bytes found.
        found: [u8; 4],
    },
    /// The version is not [`VERSION`].
    UnknownVersion {
        /// The version found.
        found: u8,
    },
    /// The blob's shapes differ from the decoder's `J` and `B`.
    ShapeMismatch {
        /// Joints in the blob.
        joints: u8,
        /// Basis functions in the blob.
        basis: u8,
        /// Joints the decoder expects.
        expected_joints: usize,
        /// Basis functions the decoder expects.
        expected_basis: usize,
    },
    /// The stored CRC differs from the CRC of the contents.
    BadCrc {
        /// The CRC stored in the blob.
        stored: u32,
        /// The CRC computed over the contents.
        computed: u32,
    },
    /// A float field is NaN or infinite.
    NonFinite {
        /// Byte offset of the float.
        offset: usize,
    },
    /// The blob is shorter than its shapes require.
    Truncated {
        /// Bytes given.
        len: usize,
        /// Bytes required.
        expected: usize,
    },
    /// The blob is longer than its shapes require.
    Oversized {
        /// Bytes given.
        len: usize,
        /// Bytes required.
        expected: usize,
    },
    /// A parameter is finite but out of range.
    InvalidParameter(Parameter),
    /// The encoder's output buffer is too small.
    BufferTooSmall {
        /// Bytes needed.
        needed: usize,
    },
}

impl BlobError {
    /// A small number per variant, for a firmware to report (an LED code, an exit status).
    pub const fn code(&self) -> u8 {
        match self {
            Self::BadMagic { .. } => 1,
            Self::UnknownVersion { .. } => 2,
            Self::ShapeMismatch { .. } => 3,
            Self::BadCrc { .. } => 4,
            Self::NonFinite { .. } => 5,
            Self::Truncated { .. } => 6,
            Self::Oversized { .. } => 7,
            Self::InvalidParameter(_) => 8,
            Self::BufferTooSmall { .. } => 9,
        }
    }
}

impl core::fmt::Display for BlobError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::BadMagic { found } => write!(f, "bad magic {found:02x?}, expected \"RPRS\""),
            Self::UnknownVersion { found } => {
                write!(f, "unknown blob version {found}, expected {VERSION}")
            }
            Self::ShapeMismatch {
                joints,
                basis,
                expected_joints,
                expected_basis,
            } => write!(
                f,
                "shape mismatch: blob has {joints} joints x {basis} basis functions, \
                 this build expects {expected_joints} x {expected_basis}"
            ),
            Self::BadCrc { stored, computed } => write!(
                f,
                "bad CRC: stored {stored:#010x}, computed {computed:#010x}"
            ),
            Self::NonFinite { offset } => write!(f, "non-finite number at byte {offset}"),
            Self::Truncated { len, expected } => {
                write!(f, "truncated blob: {len} bytes, expected {expected}")
            }
            Self::Oversized { len, expected } => {
                write!(f, "oversized blob: {len} bytes, expected {expected}")
            }
            Self::InvalidParameter(p) => write!(f, "parameter out of range: {p:?}"),
            Self::BufferTooSmall { needed } => {
                write!(f, "output buffer too small: {needed} bytes needed")
            }
        }
    }
}

impl core::error::Error for BlobError {}

/// The validated contents of a blob for `J` joints and `B` basis functions per joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SkillBlob<const J: usize, const B: usize> {
    width: f32,
    tick_us: u16,
    ticks: u16,
    position_limits: [[f32; 2]; J],
    velocity_limits: [f32; J],
    weights: [[f32; B]; J],
}

impl<const J: usize, const B: usize> SkillBlob<J, B> {
    /// A validated skill: basis width `width` (phase units), tick period `tick_us` (µs), `ticks`
    /// ticks, per-joint `[min, max]` positions (rad) and maximum speeds (rad/s), and the mean
    /// weights `weights[j][b]`.
    ///
    /// # Errors
    /// [`BlobError::NonFinite`] (offset as in the blob) for a NaN or infinite float,
    /// [`BlobError::InvalidParameter`] for a value out of range.
    pub fn new(
        width: f32,
        tick_us: u16,
        ticks: u16,
        position_limits: [[f32; 2]; J],
        velocity_limits: [f32; J],
        weights: [[f32; B]; J],
    ) -> Result<Self, BlobError> {
        assert_shape::<J, B>();
        let s = Self {
            width,
            tick_us,
            ticks,
            position_limits,
            velocity_limits,
            weights,
        };
        s.validate(0)?;
        Ok(s)
    }

    /// Finite and in-range checks; `reserved` is the header's reserved byte.
    fn validate(&self, reserved: u8) -> Result<(), BlobError> {
        if !self.width.is_finite() {
            return Err(BlobError::NonFinite { offset: 8 });
        }
        let mut offset = HEADER_LEN;
        let mut finite = |x: f32| {
            let at = offset;
            offset += 4;
            if x.is_finite() {
                Ok(())
            } else {
                Err(BlobError::NonFinite { offset: at })
            }
        };
        for lim in &self.position_limits {
            finite(lim[0])?;
            finite(lim[1])?;
        }
        for v in &self.velocity_limits {
            finite(*v)?;
        }
        for row in &self.weights {
            for w in row {
                finite(*w)?;
            }
        }
        let bad = |p| Err(BlobError::InvalidParameter(p));
        if reserved != 0 {
            return bad(Parameter::Reserved);
        }
        if !(MIN_WIDTH..=MAX_WIDTH).contains(&self.width) {
            return bad(Parameter::Width);
        }
        if self.tick_us == 0 {
            return bad(Parameter::TickPeriod);
        }
        if self.ticks == 0 {
            return bad(Parameter::TickCount);
        }
        if self.position_limits.iter().any(|l| l[0] > l[1]) {
            return bad(Parameter::PositionLimits);
        }
        if self.velocity_limits.iter().any(|v| *v <= 0.0) {
            return bad(Parameter::VelocityLimit);
        }
        if self.weights.iter().flatten().any(|w| w.abs() > 1e6) {
            return bad(Parameter::Weight);
        }
        Ok(())
    }

    /// The basis width `h` (phase units).
    pub fn width(&self) -> f32 {
        self.width
    }
    /// The tick period in microseconds.
    pub fn tick_us(&self) -> u16 {
        self.tick_us
    }
    /// The tick period in seconds.
    pub fn tick_s(&self) -> f32 {
        f32::from(self.tick_us) * 1e-6
    }
    /// The number of ticks `N`.
    pub fn ticks(&self) -> u16 {
        self.ticks
    }
    /// The movement duration `T = N * tick` in seconds.
    pub fn duration_s(&self) -> f32 {
        f32::from(self.ticks) * self.tick_s()
    }
    /// Per joint `[min, max]` position (rad).
    pub fn position_limits(&self) -> &[[f32; 2]; J] {
        &self.position_limits
    }
    /// Per joint maximum speed (rad/s).
    pub fn velocity_limits(&self) -> &[f32; J] {
        &self.velocity_limits
    }
    /// Mean weights `weights[j][b]`.
    pub fn weights(&self) -> &[[f32; B]; J] {
        &self.weights
    }

    /// Write the blob into `out`, returning the number of bytes written ([`encoded_len`]`(J, B)`).
    ///
    /// # Errors
    /// [`BlobError::BufferTooSmall`] when `out` is shorter than the blob.
    pub fn encode(&self, out: &mut [u8]) -> Result<usize, BlobError> {
        let needed = encoded_len(J, B);
        let Some(out) = out.get_mut(..needed) else {
            return Err(BlobError::BufferTooSmall { needed });
        };
        let mut w = Writer { out, at: 0 };
        w.put(&MAGIC);
        // J and B fit in a byte: checked at compile time in `new`, the only constructor.
        w.put(&[VERSION, J as u8, B as u8, 0]);
        w.put(&self.width.to_le_bytes());
        w.put(&self.tick_us.to_le_bytes());
        w.put(&self.ticks.to_le_bytes());
        for lim in &self.position_limits {
            w.put(&lim[0].to_le_bytes());
            w.put(&lim[1].to_le_bytes());
        }
        for v in &self.velocity_limits {
            w.put(&v.to_le_bytes());
        }
        for row in &self.weights {
            for x in row {
                w.put(&x.to_le_bytes());
            }
        }
        let crc = crc32(w.out.get(..w.at).unwrap_or_default());
        w.put(&crc.to_le_bytes());
        Ok(w.at)
    }
}

struct Writer<'a> {
    out: &'a mut [u8],
    at: usize,
}

impl Writer<'_> {
    fn put(&mut self, bytes: &[u8]) {
        if let Some(dst) = self.out.get_mut(self.at..self.at + bytes.len()) {
            dst.copy_from_slice(bytes);
        }
        self.at += bytes.len();
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> Result<[u8; N], BlobError> {
        let end = self.at.saturating_add(N);
        let arr: Option<[u8; N]> = self.bytes.get(self.at..end).and_then(|s| s.try_into().ok());
        self.at = end;
        arr.ok_or(BlobError::Truncated {
            len: self.bytes.len(),
            expected: end,
        })
    }
    fn f32(&mut self) -> Result<f32, BlobError> {
        Ok(f32::from_le_bytes(self.take()?))
    }
    fn u16(&mut self) -> Result<u16, BlobError> {
        Ok(u16::from_le_bytes(self.take()?))
    }
}

/// The shapes a blob can have, checked at compile time where a blob is made ([`SkillBlob::new`],
/// [`decode`]): 1 to 255 joints, 2 to 255 basis functions. So no `SkillBlob` of another shape
/// exists, and `Replay` may count on `B >= 2`.
const fn assert_shape<const J: usize, const B: usize>() {
    const {
        assert!(J >= 1 && J <= 255, "1 to 255 joints");
        assert!(B >= 2 && B <= 255, "2 to 255 basis functions");
    };
}

/// Decode and verify a blob for `J` joints and `B` basis functions (see the module docs for the
/// order of the checks).
///
/// # Errors
/// One [`BlobError`] variant per kind of defect; never panics.
pub fn decode<const J: usize, const B: usize>(bytes: &[u8]) -> Result<SkillBlob<J, B>, BlobError> {
    // no decoder of another shape (no basis functions, say) can be built
    assert_shape::<J, B>();
    let expected = encoded_len(J, B);
    // Without the 8 bytes of magic, version and shapes nothing can be checked: the blob is short of
    // the full length this decoder reads (not merely of the 4 or 8 bytes it was about to read).
    if bytes.len() < 8 {
        return Err(BlobError::Truncated {
            len: bytes.len(),
            expected,
        });
    }
    let mut r = Reader { bytes, at: 0 };
    let magic: [u8; 4] = r.take()?;
    let [version, joints, basis, reserved] = r.take()?;
    if magic != MAGIC {
        return Err(BlobError::BadMagic { found: magic });
    }
    if version != VERSION {
        return Err(BlobError::UnknownVersion { found: version });
    }
    if usize::from(joints) != J || usize::from(basis) != B {
        return Err(BlobError::ShapeMismatch {
            joints,
            basis,
            expected_joints: J,
            expected_basis: B,
        });
    }
    if bytes.len() < expected {
        return Err(BlobError::Truncated {
            len: bytes.len(),
            expected,
        });
    }
    if bytes.len() > expected {
        return Err(BlobError::Oversized {
            len: bytes.len(),
            expected,
        });
    }
    let body = bytes.get(..expected - 4).unwrap_or_default();
    let stored = bytes
        .get(expected - 4..)
        .and_then(|s| s.try_into().ok())
        .map_or(0, u32::from_le_bytes);
    let computed = crc32(body);
    if stored != computed {
        return Err(BlobError::BadCrc { stored, computed });
    }
    let width = r.f32()?;
    let tick_us = r.u16()?;
    let ticks = r.u16()?;
    let mut position_limits = [[0.0; 2]; J];
    for lim in &mut position_limits {
        lim[0] = r.f32()?;
        lim[1] = r.f32()?;
    }
    let mut velocity_limits = [0.0; J];
    for v in &mut velocity_limits {
        *v = r.f32()?;
    }
    let mut weights = [[0.0; B]; J];
    for row in &mut weights {
        for x in row {
            *x = r.f32()?;
        }
    }
    let s = SkillBlob {
        width,
        tick_us,
        ticks,
        position_limits,
        velocity_limits,
        weights,
    };
    s.validate(reserved)?;
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const LEN: usize = encoded_len(3, 6);

    fn example() -> SkillBlob<3, 6> {
        let mut weights = [[0.0; 6]; 3];
        for (j, row) in weights.iter_mut().enumerate() {
            for (b, w) in row.iter_mut().enumerate() {
                *w = 0.3 * j as f32 - 0.1 * b as f32 + 0.05;
            }
        }
        SkillBlob::new(
            0.2,
            4000,
            1250,
            [[-2.5, 2.5], [-2.0, 2.0], [-1.5, 1.5]],
            [3.0, 3.5, 4.0],
            weights,
        )
        .unwrap()
    }

    fn bytes() -> [u8; LEN] {
        let mut buf = [0u8; LEN];
        assert_eq!(example().encode(&mut buf), Ok(LEN));
        buf
    }

    /// Re-seal `buf` with a correct CRC after editing it.
    /// `decode` either refuses `data` with a numbered error (codes 1-9) or accepts a blob that
    /// re-encodes to `data` byte for byte.
    fn decodes_faithfully<const J: usize, const B: usize>(
        data: &[u8],
    ) -> Result<(), proptest::test_runner::TestCaseError> {
        match decode::<J, B>(data) {
            Ok(blob) => {
                let mut out = [0u8; 512];
                let n = blob.encode(&mut out);
                prop_assert_eq!(n, Ok(data.len()));
                prop_assert_eq!(&out[..data.len()], data);
            }
            Err(e) => prop_assert!((1..=9).contains(&e.code()), "{:?}", e),
        }
        Ok(())
    }

    fn reseal(buf: &mut [u8]) {
        let n = buf.len();
        let crc = crc32(&buf[..n - 4]);
        buf[n - 4..].copy_from_slice(&crc.to_le_bytes());
    }

    #[test]
    fn three_by_six_is_128_bytes_and_round_trips() {
        assert_eq!(LEN, 128);
        assert_eq!(decode::<3, 6>(&bytes()), Ok(example()));
        assert_eq!(&bytes()[..8], b"RPRS\x01\x03\x06\x00");
    }

    #[test]
    fn each_defect_has_its_own_error() {
        let good = bytes();
        let mut b = good;
        b[0] = b'X';
        assert!(matches!(
            decode::<3, 6>(&b),
            Err(BlobError::BadMagic { .. })
        ));
        let mut b = good;
        b[4] = 2;
        assert_eq!(
            decode::<3, 6>(&b),
            Err(BlobError::UnknownVersion { found: 2 })
        );
        assert!(matches!(
            decode::<2, 6>(&good),
            Err(BlobError::ShapeMismatch { joints: 3, .. })
        ));
        assert!(matches!(
            decode::<3, 5>(&good),
            Err(BlobError::ShapeMismatch { basis: 6, .. })
        ));
        let mut b = good;
        b[40] ^= 1;
        assert!(matches!(decode::<3, 6>(&b), Err(BlobError::BadCrc { .. })));
        let mut b = good;
        b[16 + 12 * 3..16 + 12 * 3 + 4].copy_from_slice(&f32::NAN.to_le_bytes());
        reseal(&mut b);
        assert_eq!(decode::<3, 6>(&b), Err(BlobError::NonFinite { offset: 52 }));
        assert_eq!(
            decode::<3, 6>(&good[..100]),
            Err(BlobError::Truncated {
                len: 100,
                expected: 128
            })
        );
        // A blob shorter than its header once said "expected 4" or "expected 8".
        for len in [0, 3, 5, 7] {
            assert_eq!(
                decode::<3, 6>(&good[..len]),
                Err(BlobError::Truncated { len, expected: 128 })
            );
        }
        assert_eq!(
            decode::<1, 2>(&good[..5]),
            Err(BlobError::Truncated {
                len: 5,
                expected: encoded_len(1, 2)
            })
        );
        let mut long = [0u8; LEN + 1];
        long[..LEN].copy_from_slice(&good);
        assert_eq!(
            decode::<3, 6>(&long),
            Err(BlobError::Oversized {
                len: 129,
                expected: 128
            })
        );
        let mut b = good;
        b[8..12].copy_from_slice(&0.01f32.to_le_bytes());
        reseal(&mut b);
        assert_eq!(
            decode::<3, 6>(&b),
            Err(BlobError::InvalidParameter(Parameter::Width))
        );
        let mut b = good;
        b[7] = 1;
        reseal(&mut b);
        assert_eq!(
            decode::<3, 6>(&b),
            Err(BlobError::InvalidParameter(Parameter::Reserved))
        );
        let mut small = [0u8; 10];
        assert_eq!(
            example().encode(&mut small),
            Err(BlobError::BufferTooSmall { needed: 128 })
        );
    }

    /// Each range check bites exactly at its documented bound: a minimum above the maximum is
    /// refused and a minimum equal to it (a joint held at one position) is not; a weight of
    /// magnitude 1e6 is accepted, the next `f32` above it and 2e6 are refused.
    #[test]
    fn parameters_are_refused_exactly_at_their_bounds() {
        let e = example();
        let with = |limits: [[f32; 2]; 3], weights: [[f32; 6]; 3]| {
            SkillBlob::<3, 6>::new(
                e.width(),
                e.tick_us(),
                1250,
                limits,
                [3.0, 3.5, 4.0],
                weights,
            )
        };
        let limits = [[-2.5, 2.5], [-2.0, 2.0], [-1.5, 1.5]];
        let weights = [[0.1; 6]; 3];
        assert!(with(limits, weights).is_ok());
        let mut held = limits;
        held[1] = [0.3, 0.3];
        assert!(with(held, weights).is_ok());
        let mut inverted = limits;
        inverted[2] = [0.5, -0.5];
        assert_eq!(
            with(inverted, weights),
            Err(BlobError::InvalidParameter(Parameter::PositionLimits))
        );
        for (w, ok) in [
            (1e6f32, true),
            (-1e6, true),
            (f32::from_bits(1e6f32.to_bits() + 1), false),
            (2e6, false),
            (-2e6, false),
        ] {
            let mut ws = weights;
            ws[2][5] = w;
            let got = with(limits, ws);
            if ok {
                assert!(got.is_ok(), "{w}: {got:?}");
            } else {
                assert_eq!(
                    got,
                    Err(BlobError::InvalidParameter(Parameter::Weight)),
                    "{w}"
                );
            }
        }
    }

    /// Exactly the 8 header bytes are enough to check the header: a bad magic there is reported
    /// as such, and a good header is then short of the full length.
    #[test]
    fn an_eight_byte_header_is_checked_before_the_length() {
        let good = bytes();
        let mut b = [0u8; 8];
        b.copy_from_slice(&good[..8]);
        b[0] = b'X';
        assert!(matches!(
            decode::<3, 6>(&b),
            Err(BlobError::BadMagic { .. })
        ));
        assert_eq!(
            decode::<3, 6>(&good[..8]),
            Err(BlobError::Truncated {
                len: 8,
                expected: 128
            })
        );
    }

    /// Every error says what is wrong, with the numbers that say where.
    #[test]
    fn errors_name_their_cause() {
        let cases: [(BlobError, &str); 9] = [
            (BlobError::BadMagic { found: *b"XPRS" }, "bad magic"),
            (BlobError::UnknownVersion { found: 7 }, "version 7"),
            (
                BlobError::ShapeMismatch {
                    joints: 2,
                    basis: 5,
                    expected_joints: 3,
                    expected_basis: 6,
                },
                "2 joints x 5 basis functions",
            ),
            (
                BlobError::BadCrc {
                    stored: 1,
                    computed: 2,
                },
                "bad CRC",
            ),
            (BlobError::NonFinite { offset: 52 }, "byte 52"),
            (
                BlobError::Truncated {
                    len: 100,
                    expected: 128,
                },
                "100 bytes, expected 128",
            ),
            (
                BlobError::Oversized {
                    len: 129,
                    expected: 128,
                },
                "129 bytes, expected 128",
            ),
            (
                BlobError::InvalidParameter(Parameter::Weight),
                "out of range: Weight",
            ),
            (
                BlobError::BufferTooSmall { needed: 128 },
                "128 bytes needed",
            ),
        ];
        for (e, want) in cases {
            let text = std::string::ToString::to_string(&e);
            assert!(text.contains(want), "{e:?}: {text:?}");
        }
    }

    #[test]
    fn error_codes_are_distinct() {
        let errors = [
            BlobError::BadMagic { found: [0; 4] },
            BlobError::UnknownVersion { found: 0 },
            BlobError::ShapeMismatch {
                joints: 0,
                basis: 0,
                expected_joints: 0,
                expected_basis: 0,
            },
            BlobError::BadCrc {
                stored: 0,
                computed: 0,
            },
            BlobError::NonFinite { offset: 0 },
            BlobError::Truncated {
                len: 0,
                expected: 0,
            },
            BlobError::Oversized {
                len: 0,
                expected: 0,
            },
            BlobError::InvalidParameter(Parameter::Width),
            BlobError::BufferTooSmall { needed: 0 },
        ];
        for (i, a) in errors.iter().enumerate() {
            for b in &errors[i + 1..] {
                assert_ne!(a.code(), b.code());
            }
        }
    }

    /// Every one of the 1024 single-bit flips and every truncation of a valid blob is refused.
    #[test]
    fn every_single_bit_flip_and_truncation_is_refused() {
        let good = bytes();
        for bit in 0..LEN * 8 {
            let mut b = good;
            b[bit / 8] ^= 1 << (bit % 8);
            assert!(decode::<3, 6>(&b).is_err(), "flip of bit {bit} accepted");
        }
        for len in 0..LEN {
            assert!(
                matches!(
                    decode::<3, 6>(&good[..len]),
                    Err(BlobError::Truncated { expected: 128, .. })
                ),
                "truncation to {len} bytes"
            );
        }
    }

    proptest! {
        #![proptest_config(crate::testing::seeded(2000, 5))]

        /// Arbitrary bytes never panic the decoder, and what it returns holds: a refusal has one of
        /// the numbered codes, an accepted blob re-encodes to exactly the bytes it came from.
        #[test]
        fn arbitrary_bytes_never_panic(data in proptest::collection::vec(any::<u8>(), 0..300)) {
            decodes_faithfully::<3, 6>(&data)?;
            decodes_faithfully::<1, 2>(&data)?;
        }

        /// As above behind a valid header, at the exact length half of the time and resealed (a
        /// valid CRC) half of the time, so that the later checks and the accepting path are reached.
        #[test]
        fn arbitrary_bytes_behind_a_valid_header_never_panic(
            tail in prop_oneof![
                proptest::collection::vec(any::<u8>(), LEN - 8),
                proptest::collection::vec(any::<u8>(), 0..200),
            ],
            seal in any::<bool>(),
        ) {
            let mut data = b"RPRS\x01\x03\x06\x00".to_vec();
            data.extend_from_slice(&tail);
            if seal && data.len() >= 4 {
                reseal(&mut data);
            }
            decodes_faithfully::<3, 6>(&data)?;
        }

        #[test]
        fn bit_flips_are_rejected(bits in proptest::collection::btree_set(0usize..LEN * 8, 1..=3)) {
            let mut b = bytes();
            for bit in &bits {
                b[bit / 8] ^= 1 << (bit % 8);
            }
            prop_assert!(decode::<3, 6>(&b).is_err(), "flips {:?} accepted", bits);
        }
    }
}
