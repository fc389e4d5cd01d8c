//! Property tests across crates, on the real skill libraries: every transfer from any source set is a
//! valid search distribution, and skill files round-trip bit-exactly.
#![allow(clippy::unwrap_used)]

use proptest::prelude::*;

#[path = "../../core/src/testing.rs"]
mod testing;
use reprise_core::linalg::is_spd;
use reprise_sim::eval::experiment::{self, Init, Setup, Target, initial};
use reprise_sim::io::skill_file::SkillFile;
use reprise_sim::sim::dataset::{Dataset, library};

proptest! {
    #![proptest_config(testing::seeded(48, 0x7E57))]

    /// For any target, any non-empty source set without it and any k, partial, full and baseline
    /// initialisations are finite and SPD, and k-NN picks k distinct sources from the set.
    #[test]
    fn every_transfer_is_a_valid_search_distribution(
        b in any::<bool>(), target in 1usize..=10, mask in 1u16..1024, k_raw in 1usize..10, seed in any::<u64>(),
    ) {
        let dataset = if b { Dataset::B } else { Dataset::A };
        let skills = library(dataset).unwrap();
        let lib: Vec<usize> = (1..=10).filter(|&t| t != target && mask & (1 << (t - 1)) != 0).collect();
        prop_assume!(!lib.is_empty());
        let k = 1 + (k_raw - 1) % lib.len();
        for init in [Init::Partial, Init::Full, Init::Baseline] {
            let setup = Setup {
                dataset, target: Target::Task(target), init, k, library: lib.clone(), library_files: Vec::new(),
                iterations: 1, samples: 2, epsilon: 0.5, scale: 0.05, seed,
                estimator: experiment::library_estimator(), combine: experiment::CombineRule::default(),
                stop: None,
                baseline_spread: reprise_sim::eval::experiment::BASELINE_RANDOM_STD,
                learner: reprise_sim::learn::Algorithm::Reps,
            };
            let (dist, picked) = initial(&setup, &skills).unwrap();
            prop_assert!(dist.mean.iter().all(|v| v.is_finite()));
            prop_assert!(is_spd(&dist.cov), "{init} not SPD");
            if init != Init::Baseline {
                prop_assert_eq!(picked.len(), k);
                prop_assert!(picked.iter().all(|p| lib.iter().any(|&t| *p == experiment::SourceId::Task(t))));
                let mut sorted = picked.clone();
                sorted.sort_unstable();
                sorted.dedup();
                prop_assert_eq!(sorted.len(), k);
            }
        }
    }

    /// Skill files of library skills with perturbed means round-trip bit-exactly.
    #[test]
    fn skill_files_round_trip(task in 0usize..10, delta in -1.0f64..1.0, idx in 0usize..18) {
        let mut skill = library(Dataset::A).unwrap()[task].clone();
        let mut mean = *skill.promp.mean();
        mean[idx] += delta;
        skill.promp = reprise_sim::HostProMp::new(*skill.promp.basis(), mean, *skill.promp.cov(), skill.promp.obs_var()).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.json");
        SkillFile::from_skill("x", &skill, experiment::library_estimator()).save(&p).unwrap();
        let (_, back) = SkillFile::load(&p).unwrap();
        prop_assert_eq!(back, skill);
    }
}
