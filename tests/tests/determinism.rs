//! Determinism across crates: a whole learning run (core REPS + host rollouts) is bit-identical on 1
//! and 2 threads and across runs, and depends on its seed.
#![allow(clippy::unwrap_used)]

use reprise_sim::eval::experiment::{self, Init, Setup, Target};
use reprise_sim::sim::dataset::Dataset;

fn setup(seed: u64) -> Setup {
    Setup {
        dataset: Dataset::A,
        target: Target::Task(5),
        init: Init::Full,
        k: 2,
        library: (1..=10).filter(|&t| t != 5).collect(),
        library_files: Vec::new(),
        iterations: 3,
        samples: 10,
        epsilon: 0.5,
        scale: 0.2,
        seed,
        estimator: experiment::library_estimator(),
        combine: experiment::CombineRule::default(),
        stop: None,
        baseline_spread: reprise_sim::eval::experiment::BASELINE_RANDOM_STD,
        learner: reprise_sim::learn::Algorithm::Reps,
    }
}

fn run_with_threads(threads: usize, seed: u64) -> String {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let state = pool.install(|| experiment::run(&setup(seed), None, |_| {}).unwrap().state);
    serde_json::to_string(&state).unwrap()
}

#[test]
fn learning_is_bit_identical_across_threads_and_runs() {
    let one = run_with_threads(1, 7);
    let two = run_with_threads(2, 7);
    assert_eq!(one, two, "1 and 2 threads differ");
    assert_eq!(two, run_with_threads(2, 7), "two runs differ");
    assert_ne!(one, run_with_threads(2, 8), "the seed has no effect");
}
