//! Test support (compiled only for tests): the proptest configuration every property test uses.
//!
//! Every property test runs from a fixed seed, so the suite is deterministic: a property that fails
//! once fails every time, and a statistical bound (for example the 5-standard-error sampling test,
//! which a random seed fails about once in 7,000 runs) cannot make the suite flaky. To explore fresh
//! cases, set `REPRISE_PROPTEST_SEED`:
//!
//! ```text
//! REPRISE_PROPTEST_SEED=12345  cargo test ...   every property from seed 12345 (reproducible)
//! REPRISE_PROPTEST_SEED=random cargo test ...   a seed from the clock, printed with the test output
//! ```
//!
//! The integration tests of `core`, `host-sim` and `tests` include this file by path, so there is
//! one definition of the rule (docs/testing.md).

use proptest::test_runner::{Config, RngSeed};

/// The environment variable that replaces the fixed seeds.
pub const SEED_VAR: &str = "REPRISE_PROPTEST_SEED";

/// `cases` cases from the fixed `seed`, unless [`SEED_VAR`] names another seed (a number) or asks
/// for a fresh one (`random`).
///
/// # Panics
/// When [`SEED_VAR`] is neither a number nor `random` (a typo must not silently run the fixed seed).
pub fn seeded(cases: u32, seed: u64) -> Config {
    let rng_seed = match std::env::var(SEED_VAR) {
        Err(_) => RngSeed::Fixed(seed),
        Ok(v) if v == "random" => {
            let fresh = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(seed, |d| d.as_nanos() as u64);
            std::eprintln!("{SEED_VAR}: this property ran from seed {fresh}");
            RngSeed::Fixed(fresh)
        }
        Ok(v) => match v.parse::<u64>() {
            Ok(n) => RngSeed::Fixed(n),
            Err(_) => panic!("{SEED_VAR} must be a number or `random`, not {v:?}"),
        },
    };
    Config {
        cases,
        rng_seed,
        ..Config::default()
    }
}
