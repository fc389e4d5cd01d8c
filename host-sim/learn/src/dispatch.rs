//! From a weight count known only at run time to the learner's const generic `D`: the one dispatch
//! that `reprise serve` (a client's initial distribution) and the Python module (an array's
//! length) share.

/// The most weights a learner dispatched at run time takes ([`crate::dimensions!`]): 128, room for
/// every shape a robot file may have (8 joints of 16 basis functions).
pub const MAX_DIMENSION: usize = 128;

/// `Some(f::<D>(args…))` for the run-time weight count `d` in `1..=`[`MAX_DIMENSION`], `None` for
/// any other: one instance of `f` per supported `D`.
///
/// ```
/// fn twice<const D: usize>(x: usize) -> usize { 2 * D * x }
/// assert_eq!(reprise_learn::dimensions!(18, twice(3)), Some(108));
/// assert_eq!(reprise_learn::dimensions!(0, twice(3)), None);
/// assert_eq!(reprise_learn::dimensions!(reprise_learn::dispatch::MAX_DIMENSION + 1, twice(3)), None);
/// ```
#[macro_export]
macro_rules! dimensions {
    ($d:expr, $f:ident ( $($arg:expr),* $(,)? )) => {
        $crate::dimensions!(
            @each $d, $f, ($($arg),*),
            [1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32
             33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61
             62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90
             91 92 93 94 95 96 97 98 99 100 101 102 103 104 105 106 107 108 109 110 111 112 113 114
             115 116 117 118 119 120 121 122 123 124 125 126 127 128]
        )
    };
    (@each $d:expr, $f:ident, $args:tt, [$($n:literal)*]) => {
        match $d {
            $($n => Some($f::<$n> $args),)*
            _ => None,
        }
    };
}

#[cfg(test)]
mod tests {
    use super::MAX_DIMENSION;

    fn dimension<const D: usize>() -> usize {
        D
    }

    /// Every count in `1..=MAX_DIMENSION` reaches its own instance, and nothing outside does: the
    /// macro's list and the constant agree.
    #[test]
    fn every_supported_count_and_no_other() {
        for d in 0..=MAX_DIMENSION + 1 {
            let expected = (1..=MAX_DIMENSION).contains(&d).then_some(d);
            assert_eq!(crate::dimensions!(d, dimension()), expected, "d = {d}");
        }
    }
}
