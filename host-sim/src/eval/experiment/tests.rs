//! The experiment's unit tests: combination rules, the scale of transfer from many skills, the baseline's random parameters.

use super::defaults::{Defaults, Init, MANY_SKILLS};
use super::initial::random_parameters;
use super::*;
use crate::sim::dataset::{self, Dataset};
use crate::{HostLibrary, LIBRARY_CAPACITY};
use reprise_core::transfer;

/// Every rule prints as it parses; a blend above 100 %, without its number or in another
/// spelling is refused with the expected forms named.
#[test]
fn combination_rules_parse_what_they_print() {
    let mut rules = vec![CombineRule::Mixture, CombineRule::Average];
    rules.extend((0..=100).map(CombineRule::Blend));
    for r in rules {
        assert_eq!(r.to_string().parse::<CombineRule>().unwrap(), r);
    }
    assert_eq!(
        "blend10".parse::<CombineRule>().unwrap(),
        CombineRule::Blend(10)
    );
    for bad in [
        "blend101", "blend256", "blend", "blend-1", "Mixture", "blend 10", "",
    ] {
        let e = bad.parse::<CombineRule>().unwrap_err().to_string();
        assert!(
            e.contains(&format!("{bad:?}")) && e.contains("0-100"),
            "{bad}: {e}"
        );
    }
}

/// Partial and full transfer's scales switch at `MANY_SKILLS`, and full transfer's from one
/// skill is its own; the baseline's does not depend on `k`.
#[test]
fn transfer_from_many_skills_has_its_own_scale() {
    for d in Dataset::ALL {
        let x = Defaults::for_dataset(d);
        assert_ne!(x.scale_partial, x.scale_partial_many, "{d}");
        assert_ne!(x.scale_full, x.scale_full_many, "{d}");
        for k in 1..MANY_SKILLS {
            assert_eq!(x.scale(Init::Partial, k), x.scale_partial);
        }
        assert_eq!(x.scale(Init::Full, 1), x.scale_full_one);
        for k in 2..MANY_SKILLS {
            assert_eq!(x.scale(Init::Full, k), x.scale_full);
        }
        for k in [MANY_SKILLS, 9, LIBRARY_CAPACITY] {
            assert_eq!(x.scale(Init::Partial, k), x.scale_partial_many);
            assert_eq!(x.scale(Init::Full, k), x.scale_full_many);
        }
        for k in [1, 2, 9] {
            assert_eq!(x.scale(Init::Baseline, k), x.scale_baseline);
        }
    }
}

/// The dataset's rule applies only where rules differ: full transfer from two or more skills.
#[test]
fn the_dataset_rule_applies_to_full_transfer_from_several_skills() {
    let b = Defaults::for_dataset(Dataset::B);
    assert_ne!(b.combine, CombineRule::Mixture);
    assert_eq!(b.combine_for(Init::Full, 2), b.combine);
    assert_eq!(b.combine_for(Init::Full, 9), b.combine);
    assert_eq!(b.combine_for(Init::Full, 1), CombineRule::Mixture);
    assert_eq!(b.combine_for(Init::Partial, 2), CombineRule::Mixture);
    assert_eq!(b.combine_for(Init::Baseline, 9), CombineRule::Mixture);
    let a = Defaults::for_dataset(Dataset::A);
    assert_eq!(a.combine_for(Init::Full, 2), a.combine);
}

/// The baseline's `mu_r`: exactly `mu_N` at spread 0, the same draw for the same seed, the
/// noise scaled by the spread, another draw for another seed; an empty library is refused.
#[test]
fn random_parameters_scale_one_draw_around_the_library_mean() {
    let mut lib = HostLibrary::new();
    for sk in dataset::library_ref(Dataset::B).unwrap() {
        lib.push(sk.clone()).unwrap();
    }
    let all: Vec<usize> = (0..lib.len()).collect();
    let (mu_n, _) = transfer::combine(&lib, &all, transfer::Combine::Average).unwrap();
    assert_eq!(random_parameters(&lib, 3, 0.0).unwrap(), mu_n);
    let one = random_parameters(&lib, 3, 1.0).unwrap() - mu_n;
    let two = random_parameters(&lib, 3, 2.0).unwrap() - mu_n;
    assert!(
        one.norm() > 0.1,
        "a unit draw in 18 dimensions is far from zero"
    );
    assert!((two - one * 2.0).norm() < 1e-12 * two.norm());
    assert_ne!(random_parameters(&lib, 4, 1.0).unwrap() - mu_n, one);
    assert!(random_parameters(&HostLibrary::new(), 3, 1.0).is_err());
}

/// A setup of every optional part: a target path, a skill file among the sources, a stop rule,
/// CMA-ES; and one of none of them.
fn fingerprint_setups() -> [Setup; 2] {
    let skill = dataset::library_ref(Dataset::A).unwrap()[2].clone();
    let task = Setup {
        dataset: Dataset::A,
        target: Target::Task(4),
        init: Init::Full,
        k: 2,
        library: vec![1, 2, 3],
        library_files: Vec::new(),
        iterations: 40,
        samples: 12,
        epsilon: 0.5,
        scale: 0.2,
        seed: 9,
        estimator: library_estimator(),
        combine: CombineRule::Blend(10),
        stop: None,
        baseline_spread: BASELINE_RANDOM_STD,
        learner: crate::learn::Algorithm::Reps,
    };
    let path = Setup {
        target: Target::Path(Box::new(TargetPath {
            path: "goal.csv".into(),
            checksum: "00ff".into(),
            descriptor: skill.descriptor,
        })),
        library: vec![1, 2],
        library_files: vec![LibraryFile {
            path: "lib/001-x.json".into(),
            checksum: "abcd".into(),
            name: "x".into(),
            library_id: Some(1),
            skill,
        }],
        stop: Some(crate::learn::StopRule {
            window: 20,
            tol: 0.002,
        }),
        learner: crate::learn::Algorithm::CmaEs,
        ..task.clone()
    };
    [task, path]
}

/// The fingerprint (the setup's JSON) keeps its form: checkpoints and sweep cells of earlier runs
/// resume, and the committed packs' fingerprints rebuild. A task target is `"target":N`; a path
/// target is `"target":0` and its `target_path`.
#[test]
fn the_fingerprint_keeps_its_form() {
    let [task, path] = fingerprint_setups();
    let json = |s: &Setup| serde_json::to_string(s).unwrap();
    assert_eq!(
        json(&task),
        r#"{"dataset":"A","target":4,"init":"full","k":2,"library":[1,2,3],"iterations":40,"samples":12,"epsilon":0.5,"scale":0.2,"seed":9,"estimator":{"kind":"inverse-wishart","prior_weight":8.0,"prior_variance":0.01},"combine":{"blend":10}}"#
    );
    assert_eq!(
        json(&path),
        r#"{"dataset":"A","target":0,"target_path":{"path":"goal.csv","checksum":"00ff"},"init":"full","k":2,"library":[1,2],"library_files":[{"path":"lib/001-x.json","checksum":"abcd"}],"iterations":40,"samples":12,"epsilon":0.5,"scale":0.2,"seed":9,"estimator":{"kind":"inverse-wishart","prior_weight":8.0,"prior_variance":0.01},"combine":{"blend":10},"stop":{"window":20,"tol":0.002},"learner":"cma-es"}"#
    );
}

/// The sources of a run are numbered per kind: tasks by their ids, skill files from 1 in the
/// order given, and a library folder's skill is named by its id there, as `reprise library list`
/// shows it.
#[test]
fn sources_are_named_as_the_library_names_them() {
    let [_, setup] = fingerprint_setups();
    let setup = Setup {
        init: Init::Baseline,
        learner: crate::learn::Algorithm::Reps,
        ..setup
    };
    let skills = setup.skills().unwrap();
    let (_, selected) = initial(&setup, skills).unwrap();
    assert_eq!(
        selected,
        [SourceId::Task(1), SourceId::Task(2), SourceId::File(1)]
    );
    assert_eq!(
        setup.sources_label(&selected),
        "[task 1, task 2, skill 1 of lib]"
    );
    let alone = Setup {
        library_files: vec![LibraryFile {
            library_id: None,
            ..setup.library_files[0].clone()
        }],
        ..setup.clone()
    };
    assert_eq!(alone.source_label(SourceId::File(1)), "lib/001-x.json");
    assert_eq!(
        sources(&setup, &selected).unwrap()[2].checksum,
        setup.library_files[0].checksum
    );
    assert!(sources(&setup, &[SourceId::File(2)]).is_err());
}

/// An initialisation's name parses back to it, for every one; no other name parses, and only
/// the baseline does not transfer.
#[test]
fn every_initialisation_prints_and_parses_back() {
    for init in Init::ALL {
        assert_eq!(init.to_string().parse::<Init>().unwrap(), init);
        assert_eq!(init.transfers(), init != Init::Baseline);
    }
    let err = "Full".parse::<Init>().unwrap_err().to_string();
    assert!(err.contains("baseline, partial, full"), "{err}");
    assert_eq!(Init::transfers_named(" or "), "partial or full");
    assert_eq!(Init::transfers_named("|"), "partial|full");
    assert_eq!(Init::transfer_named("full"), Some(Init::Full));
    assert_eq!(Init::transfer_named("partial"), Some(Init::Partial));
    assert_eq!(Init::transfer_named("baseline"), None);
    assert_eq!(Init::transfer_named("Full"), None);
}
