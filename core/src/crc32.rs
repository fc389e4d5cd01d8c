//! CRC-32 (IEEE 802.3, as in zlib, PNG and Ethernet), written out so that the core needs no crate for it.
//!
//! Why not the `crc` crate (3.x): its implementations are a 256-entry table (`Table<1>`, its
//! default: 1,024 bytes of flash for a 32-bit CRC), 16 x 256 entries (`Table<16>`, 16 KiB) or no
//! table (`NoTable`: eight shift-and-XOR steps per byte). The nibble table here is 64 bytes and
//! takes two look-ups per byte, which fits a firmware that checks one 128-byte blob at start-up.
//! (Sizes from the crate's documentation, not measured in this firmware.) The project's one hash
//! besides it is FNV-1a 64, [`crate::Fnv1a64`], also the core's own: ten lines whose bit order is
//! part of the replay digest's definition.
//!
//! Parameters: polynomial `0x04C11DB7` used reflected (`0xEDB88320`), initial value `0xFFFFFFFF`,
//! input and output reflected, final XOR `0xFFFFFFFF`. The check value of the ASCII string
//! `123456789` is `0xCBF43926`. The update works a nibble at a time through a 16-entry table
//! (64 bytes of flash) built at compile time: two table look-ups per byte instead of eight
//! shift-and-XOR steps.
//!
//! # Example
//! ```
//! assert_eq!(reprise_core::crc32::crc32(b"123456789"), 0xCBF4_3926);
//! ```

/// The reflected IEEE polynomial.
pub const POLY: u32 = 0xEDB8_8320;

const fn nibble_table() -> [u32; 16] {
    let mut t = [0u32; 16];
    let mut i = 0;
    while i < 16 {
        let mut c = i as u32;
        let mut k = 0;
        while k < 4 {
            c = if c & 1 == 1 { (c >> 1) ^ POLY } else { c >> 1 };
            k += 1;
        }
        t[i] = c;
        i += 1;
    }
    t
}

const TABLE: [u32; 16] = nibble_table();

/// Feed `bytes` into a running (pre-inverted) CRC state.
pub fn update(mut crc: u32, bytes: &[u8]) -> u32 {
    for &byte in bytes {
        crc ^= u32::from(byte);
        // `& 0xF` keeps the index below 16, so the look-ups cannot fail; the fallback is unreachable.
        crc = (crc >> 4) ^ TABLE.get((crc & 0xF) as usize).copied().unwrap_or(0);
        crc = (crc >> 4) ^ TABLE.get((crc & 0xF) as usize).copied().unwrap_or(0);
    }
    crc
}

/// The CRC-32 of `bytes`.
pub fn crc32(bytes: &[u8]) -> u32 {
    !update(!0, bytes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The bit-at-a-time definition.
    fn reference(bytes: &[u8]) -> u32 {
        let mut crc = !0u32;
        for &b in bytes {
            crc ^= u32::from(b);
            for _ in 0..8 {
                crc = if crc & 1 == 1 {
                    (crc >> 1) ^ POLY
                } else {
                    crc >> 1
                };
            }
        }
        !crc
    }

    #[test]
    fn golden_check_values() {
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(crc32(b""), 0);
        assert_eq!(crc32(b"a"), 0xE8B7_BE43);
        assert_eq!(
            crc32(b"The quick brown fox jumps over the lazy dog"),
            0x414F_A339
        );
    }

    proptest! {
        #![proptest_config(crate::testing::seeded(256, 32))]

        #[test]
        fn matches_the_bitwise_definition(data in proptest::collection::vec(any::<u8>(), 0..200)) {
            prop_assert_eq!(crc32(&data), reference(&data));
        }

        #[test]
        fn incremental_equals_one_shot(data in proptest::collection::vec(any::<u8>(), 0..200), cut in 0usize..200) {
            let cut = cut.min(data.len());
            prop_assert_eq!(!update(update(!0, &data[..cut]), &data[cut..]), crc32(&data));
        }
    }
}
