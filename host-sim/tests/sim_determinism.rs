//! Rollouts are bit-identical across thread counts and runs, and one rollout matches a golden hash.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use reprise_core::Rng;
use reprise_sim::sim::dataset::{self, Dataset};
use reprise_sim::sim::rollout::Scene;

/// Digest of the rollout of dataset A skill 1's mean ([`reprise_sim::sim::rollout::Rollout::digest`]).
/// If a deliberate change of the scene, the datasets or rapier alters it, regenerate it by running
/// this test with `-- --nocapture` and copying the printed value. A pure determinism pin: it says that
/// something changed, not what is right (the behavioural tests in `sim_scene.rs` and `sim_library.rs`
/// say that).
///
/// The value is that of the position-controlled (kinematic) arm on rapier2d 0.34, commanded by the
/// controller's own limited replay, with the links out of reach left out of the step.
const GOLDEN_A1: u64 = 0xba8c_6cc5_c8f8_2201;

fn batch() -> Vec<nalgebra::SVector<f64, { reprise_sim::WEIGHTS }>> {
    let lib = dataset::library_ref(Dataset::A).unwrap();
    let mut rng = Rng::from_seed(42);
    (0..6)
        .map(|i| {
            let mut w = *lib[i % lib.len()].promp.mean();
            for x in w.iter_mut() {
                *x += 0.05 * rng.gaussian();
            }
            w
        })
        .collect()
}

#[test]
fn bit_identical_across_thread_counts_and_runs() {
    let scene = Scene::new(Dataset::A);
    let ws = batch();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| scene.rollout_batch(&ws))
    };
    let one = run(1);
    let two = run(2);
    let again = run(2);
    let digests = |rs: &[reprise_sim::sim::rollout::Rollout]| {
        rs.iter().map(|r| r.digest()).collect::<Vec<_>>()
    };
    assert_eq!(digests(&one), digests(&two));
    assert_eq!(digests(&two), digests(&again));
    assert_eq!(one, two);
    // a freshly built scene gives the same result as well
    assert_eq!(
        Scene::new(Dataset::A).rollout(&ws[0]).digest(),
        one[0].digest()
    );
}

#[test]
fn golden_hash_of_one_rollout() {
    let lib = dataset::library_ref(Dataset::A).unwrap();
    let r = Scene::new(Dataset::A).rollout(lib[0].promp.mean());
    let d = r.digest();
    println!("digest of dataset A skill 1: {d:#018x}");
    assert_eq!(
        d, GOLDEN_A1,
        "rollout digest changed: {d:#018x}. If the change of the scene/datasets/rapier is intended, set \
         GOLDEN_A1 in host-sim/tests/sim_determinism.rs to this value (printed with -- --nocapture)"
    );
}
