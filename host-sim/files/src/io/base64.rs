//! Base64 (RFC 4648, standard alphabet, with padding) of f64 arrays as little-endian bytes: the
//! compact, bit-exact encoding of vectors in the serve protocol (`--encoding base64`), which a
//! Python client decodes with `base64.b64decode` and `array('d').frombytes` in microseconds.

use anyhow::{Result, bail, ensure};

const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// Append the base64 of `bytes` to `out`.
pub fn encode_into(bytes: &[u8], out: &mut String) {
    out.reserve(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = u32::from(b[0]) << 16 | u32::from(b[1]) << 8 | u32::from(b[2]);
        for (i, shift) in [18, 12, 6, 0].into_iter().enumerate() {
            if i <= chunk.len() {
                out.push(char::from(ALPHABET[(n >> shift) as usize & 63]));
            } else {
                out.push('=');
            }
        }
    }
}

/// The base64 of the little-endian bytes of `values`.
pub fn encode_f64(values: impl IntoIterator<Item = f64>) -> String {
    let bytes: Vec<u8> = values.into_iter().flat_map(f64::to_le_bytes).collect();
    let mut s = String::new();
    encode_into(&bytes, &mut s);
    s
}

fn value(c: u8) -> Option<u32> {
    match c {
        b'A'..=b'Z' => Some(u32::from(c - b'A')),
        b'a'..=b'z' => Some(u32::from(c - b'a') + 26),
        b'0'..=b'9' => Some(u32::from(c - b'0') + 52),
        b'+' => Some(62),
        b'/' => Some(63),
        _ => None,
    }
}

/// Decode padded base64.
///
/// # Errors
/// A length that is not a multiple of 4, a character outside the alphabet (naming its position), or
/// misplaced padding.
pub fn decode(text: &str) -> Result<Vec<u8>> {
    let t = text.as_bytes();
    ensure!(
        t.len().is_multiple_of(4),
        "base64 of {} characters: not a multiple of 4",
        t.len()
    );
    let mut out = Vec::with_capacity(t.len() / 4 * 3);
    for (q, quad) in t.chunks(4).enumerate() {
        let last = (q + 1) * 4 == t.len();
        let pad = quad.iter().rev().take_while(|&&c| c == b'=').count();
        ensure!(
            pad <= 2 && (pad == 0 || last),
            "base64: misplaced padding at character {}",
            q * 4
        );
        let mut n = 0u32;
        for (i, &c) in quad.iter().enumerate() {
            let v = if i >= 4 - pad {
                0
            } else {
                match value(c) {
                    Some(v) => v,
                    None => bail!(
                        "base64: character {:?} at {} is not in the alphabet",
                        char::from(c),
                        q * 4 + i
                    ),
                }
            };
            n = n << 6 | v;
        }
        let bytes = [(n >> 16) as u8, (n >> 8) as u8, n as u8];
        out.extend_from_slice(&bytes[..3 - pad]);
    }
    Ok(out)
}

/// Decode the base64 of little-endian f64 values.
///
/// # Errors
/// As [`decode`], or a byte count that is not a multiple of 8.
pub fn decode_f64(text: &str) -> Result<Vec<f64>> {
    let bytes = decode(text)?;
    ensure!(
        bytes.len().is_multiple_of(8),
        "base64 of {} bytes: not a whole number of f64 (8 bytes each)",
        bytes.len()
    );
    Ok(bytes
        .chunks_exact(8)
        .map(|c| {
            let mut b = [0u8; 8];
            b.copy_from_slice(c);
            f64::from_le_bytes(b)
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rfc_4648_vectors() {
        for (plain, coded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            let mut s = String::new();
            encode_into(plain.as_bytes(), &mut s);
            assert_eq!(s, coded);
            assert_eq!(decode(coded).unwrap(), plain.as_bytes());
        }
    }

    #[test]
    fn f64_round_trip_bit_exactly() {
        let xs = [
            0.1,
            -0.0,
            f64::MIN_POSITIVE,
            1e308,
            f64::NAN,
            f64::INFINITY,
            std::f64::consts::PI,
        ];
        let back = decode_f64(&encode_f64(xs)).unwrap();
        assert_eq!(
            back.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            xs.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        );
    }

    #[test]
    fn bad_input_is_named() {
        let e = |s: &str| format!("{:#}", decode_f64(s).unwrap_err());
        assert!(e("abc").contains("multiple of 4"));
        assert!(e("ab!d").contains("'!' at 2"));
        assert!(e("Zg==Zg==").contains("misplaced padding"));
        assert!(e("Zm9v").contains("whole number of f64"));
    }
}
