//! The sweep's unit tests: presets, overrides, the stop rule and the baseline spread in every cell, shards.
#![allow(clippy::unwrap_used)]

use super::cells::{Shard, owned};
use super::cost::cost;
use super::plan::{Overrides, Plan, Preset, ranges};
use crate::eval::experiment::{self, CombineRule, Init, Setup};
use crate::io::skill_file::Estimator;
use crate::learn::StopRule;
use crate::sim::dataset::Dataset;
use std::collections::BTreeSet;

/// `--baseline-spread` changes the baseline cells only: at the protocol's `sigma_r` the plan
/// and every fingerprint are those of a plan without the option, at another value the transfer
/// cells keep theirs (so `carry` keeps their results) and every baseline cell's differs.
#[test]
fn baseline_spread_changes_only_the_baseline_cells() {
    let plan = |spread: Option<f64>| {
        Plan::new(
            Preset::Quick,
            &[Dataset::A],
            &Overrides {
                targets: Some(vec![3]),
                baseline_spread: spread,
                ..Overrides::default()
            },
        )
        .unwrap()
    };
    let (none, half, one) = (plan(None), plan(Some(0.5)), plan(Some(1.0)));
    let json = |p: &Plan| serde_json::to_string(p).unwrap();
    assert_eq!(json(&none), json(&half));
    assert!(!json(&none).contains("baseline_spread"));
    assert!(json(&one).contains("\"baseline_spread\":1.0"));
    let read: Plan = serde_json::from_str(&json(&none)).unwrap();
    assert_eq!(read.baseline_spread, experiment::BASELINE_RANDOM_STD);
    let (a, b) = (super::cells(&none).unwrap(), super::cells(&one).unwrap());
    assert_eq!(a.len(), b.len());
    let mut baselines = 0;
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.id, y.id);
        if x.setup.init == Init::Baseline {
            baselines += 1;
            assert_ne!(x.setup.fingerprint(), y.setup.fingerprint(), "{}", x.id);
            assert!(y.setup.fingerprint().contains("\"baseline_spread\":1.0"));
        } else {
            assert_eq!(x.setup.fingerprint(), y.setup.fingerprint(), "{}", x.id);
        }
    }
    assert_eq!(baselines, 1);
    // a transfer run has no sigma_r, and a spread outside [0, 5.4] rad is refused
    let full = a.iter().find(|c| c.setup.init == Init::Full).unwrap();
    let err = Setup {
        baseline_spread: 1.0,
        ..full.setup.clone()
    }
    .validate()
    .unwrap_err();
    assert!(err.to_string().contains("does not apply to full"), "{err}");
    for bad in [-0.1, 5.5, f64::NAN, f64::INFINITY] {
        let o = Overrides {
            baseline_spread: Some(bad),
            ..Overrides::default()
        };
        let err = Plan::new(Preset::Quick, &[Dataset::A], &o).unwrap_err();
        assert!(err.to_string().contains("--baseline-spread"), "{err}");
    }
}

fn plan(preset: Preset, datasets: &[Dataset]) -> Plan {
    Plan::new(preset, datasets, &Overrides::default()).unwrap()
}

#[test]
fn presets_have_the_documented_cells() {
    let both = [Dataset::A, Dataset::B];
    for (preset, cells, per_cell) in [
        (Preset::Quick, 140, 40 * 61 + 1),
        (Preset::Large, 700, 200 * 61 + 1),
        (Preset::Small, 828, 60 * 61 + 1),
        (Preset::Ablation, 160, 200 * 61 + 1),
    ] {
        let p = plan(preset, &both);
        let all = super::cells(&p).unwrap();
        assert_eq!(all.len(), cells, "{preset}");
        let c = cost(&p, &all, all.len(), true);
        assert_eq!(c.rollouts_per_cell, per_cell);
        // ids are unique, and every seed is the hash of its id
        let ids: BTreeSet<&str> = all.iter().map(|c| c.id.as_str()).collect();
        assert_eq!(ids.len(), all.len());
        assert!(
            all.iter()
                .all(|c| c.setup.seed == crate::io::fnv1a64(c.id.as_bytes()))
        );
    }
    let p = plan(Preset::Paper, &[Dataset::A]);
    assert_eq!(super::cells(&p).unwrap().len(), 6900);
}

#[test]
fn the_ablation_names_its_variants() {
    let p = Plan::new(
        Preset::Ablation,
        &[Dataset::A],
        &Overrides {
            targets: Some(vec![3]),
            repeats: Some(1),
            ..Overrides::default()
        },
    )
    .unwrap();
    let all = super::cells(&p).unwrap();
    let ids: Vec<&str> = all.iter().map(|c| c.id.as_str()).collect();
    let large = Plan::new(
        Preset::Large,
        &[Dataset::A],
        &Overrides {
            targets: Some(vec![3]),
            repeats: Some(1),
            ..Overrides::default()
        },
    )
    .unwrap();
    let large = super::cells(&large).unwrap();
    let base = &large
        .iter()
        .find(|c| c.labels.iter().any(|l| l.to_string() == "large k=2 full"))
        .unwrap();
    assert_eq!(ids.len(), 4);
    assert_eq!(
        ids[0], base.id,
        "the default variant is the large preset's cell"
    );
    assert_eq!(all[0].setup, base.setup);
    assert_eq!(
        ids[1],
        format!("{}-average-r0", base.id.trim_end_matches("-r0"))
    );
    assert_eq!(ids[2], format!("{}-ml-r0", base.id.trim_end_matches("-r0")));
    assert_eq!(
        ids[3],
        format!("{}-ml-average-r0", base.id.trim_end_matches("-r0"))
    );
    let printed: Vec<String> = all[3].labels.iter().map(ToString::to_string).collect();
    assert_eq!(printed, ["large k=2 full [ml, average]"]);
    assert_eq!(
        all[3].setup.estimator,
        Estimator::MaximumLikelihood {
            floor: reprise_core::promp::DEFAULT_FLOOR
        }
    );
    assert_eq!(all[3].setup.combine, CombineRule::Average);
    assert!(all.iter().all(|c| c.setup.init == Init::Full));
}

#[test]
fn overrides_are_validated_and_honoured() {
    let o = |repeats, iterations, samples, targets: Option<Vec<i64>>| Overrides {
        repeats,
        iterations,
        samples,
        targets,
        stop: None,
        baseline_spread: None,
        learner: None,
    };
    let err = |o: Overrides| {
        Plan::new(Preset::Quick, &[Dataset::A], &o)
            .unwrap_err()
            .to_string()
    };
    assert_eq!(
        err(o(Some(0), None, None, None)),
        "--repeats must be between 1 and 100, got 0"
    );
    assert_eq!(
        err(o(Some(-1), None, None, None)),
        "--repeats must be between 1 and 100, got -1"
    );
    assert_eq!(
        err(o(None, Some(0), None, None)),
        "--iterations must be between 1 and 20000, got 0"
    );
    assert_eq!(
        err(o(None, None, Some(100_000_000), None)),
        "--samples must be between 2 and 10000, got 100000000"
    );
    assert_eq!(
        err(o(None, None, None, Some(vec![1, 1]))),
        "--targets names task 1 twice"
    );
    assert_eq!(
        err(o(None, None, None, Some(vec![-3]))),
        "--targets value -3 is outside 1-10"
    );
    let p = Plan::new(
        Preset::Small,
        &[Dataset::B],
        &o(Some(2), Some(7), Some(12), Some(vec![9, 2])),
    )
    .unwrap();
    assert_eq!((p.repeats, p.iterations, p.samples), (2, 7, 12));
    assert_eq!(p.targets, [2, 9]);
    assert!(
        super::cells(&p)
            .unwrap()
            .iter()
            .all(|c| c.setup.samples == 12)
    );
    assert_eq!(
        p.to_string(),
        "preset small, dataset B, targets 2, 9, 2 repeats x 7 iterations x 12 samples"
    );
    assert_eq!(
        plan(Preset::Large, &[Dataset::A, Dataset::B]).to_string(),
        "preset large, datasets A and B, targets 1-10, 5 repeats x 200 iterations x 60 samples"
    );
    assert_eq!(ranges(&[1, 2, 3, 7, 9, 10]), "1-3, 7, 9, 10");
}

/// `--stop-window --stop-tol`: every cell carries the rule under the same id (so the same seed:
/// a stopped run is the prefix of the run without it) and another fingerprint; a plan without
/// it serialises as before the option existed; bad rules are refused naming the option.
#[test]
fn a_stop_rule_reaches_every_cell_and_only_when_asked() {
    let rule = StopRule::VALIDATED;
    let with = |stop| {
        Plan::new(
            Preset::Quick,
            &[Dataset::B],
            &Overrides {
                stop,
                ..Overrides::default()
            },
        )
    };
    let (plain, stopped) = (with(None).unwrap(), with(Some(rule)).unwrap());
    let json = serde_json::to_string(&plain).unwrap();
    assert!(!json.contains("stop"), "{json}");
    let back: Plan = serde_json::from_str(&serde_json::to_string(&stopped).unwrap()).unwrap();
    assert_eq!(back, stopped);
    assert_eq!(
        stopped.to_string(),
        "preset quick, dataset B, targets 1-10, 1 repeat x 40 iterations x 60 samples, each \
         run stopping when the reward of the mean spans less than 0.002 over 20 iterations"
    );
    let (a, b) = (
        super::cells(&plain).unwrap(),
        super::cells(&stopped).unwrap(),
    );
    assert_eq!(a.len(), b.len());
    for (a, b) in a.iter().zip(&b) {
        assert_eq!((&a.id, a.setup.seed), (&b.id, b.setup.seed));
        assert_eq!((a.setup.stop, b.setup.stop), (None, Some(rule)));
        assert_ne!(a.setup.fingerprint(), b.setup.fingerprint());
    }
    let err = |stop| format!("{:#}", with(Some(stop)).unwrap_err());
    assert_eq!(
        err(StopRule {
            window: 40,
            tol: 0.1
        }),
        "--stop-window 40 must be below --iterations 40: the rule could never stop the run"
    );
    assert!(
        err(StopRule {
            window: 1,
            tol: 0.1
        })
        .contains("--stop-window must be at least 2")
    );
    assert!(
        err(StopRule {
            window: 5,
            tol: 0.0
        })
        .contains("--stop-tol")
    );
    // a sweep.json whose rule was edited is refused when read
    let mut edited = stopped.clone();
    edited.stop = Some(StopRule {
        window: 5,
        tol: f64::NAN,
    });
    assert!(edited.validate().is_err());
}

#[test]
fn shards_partition_the_enumeration() {
    let all = super::cells(&plan(Preset::Quick, &[Dataset::A])).unwrap();
    let mut seen = Vec::new();
    for i in 1..=3 {
        let s: Shard = format!("{i}/3").parse().unwrap();
        seen.extend(owned(&all, Some(s)).iter().map(|c| c.id.clone()));
    }
    seen.sort();
    let mut ids: Vec<String> = all.iter().map(|c| c.id.clone()).collect();
    ids.sort();
    assert_eq!(seen, ids);
    for bad in ["0/3", "4/3", "3", "-1/3", "a/b"] {
        assert!(bad.parse::<Shard>().is_err(), "{bad}");
    }
}

/// `settings.csv`'s columns of every label of every preset name that label alone, and agree with
/// the setup of every cell carrying it: its start, its k, a small library's size (its k) and an
/// ablation variant's estimator and rule.
#[test]
fn every_label_has_columns_its_cells_agree_with() {
    use super::label::Label;
    use std::collections::BTreeMap;
    let mut columns: BTreeMap<[String; 6], Label> = BTreeMap::new();
    for preset in [
        Preset::Quick,
        Preset::Large,
        Preset::Small,
        Preset::Ablation,
        Preset::Paper,
    ] {
        for cell in super::cells(&plan(preset, &[Dataset::A, Dataset::B])).unwrap() {
            let s = &cell.setup;
            for label in &cell.labels {
                let c = label.columns();
                assert_eq!(*columns.entry(c.clone()).or_insert(*label), *label, "{c:?}");
                let [library, size, k, init, estimator, combine] = &c;
                assert_eq!(*init, s.init.to_string(), "{label}: {}", cell.id);
                if s.init == Init::Baseline {
                    assert!(k.is_empty(), "{label}");
                } else {
                    assert_eq!(*k, s.k.to_string(), "{label}: {}", cell.id);
                }
                if library == "small" {
                    assert_eq!(*size, s.k.to_string(), "{label}: {}", cell.id);
                } else {
                    assert!(size.is_empty(), "{label}");
                }
                if preset == Preset::Ablation {
                    assert_eq!(*estimator, super::estimator_tag(&s.estimator), "{label}");
                    assert_eq!(*combine, s.combine.to_string(), "{label}");
                } else {
                    assert!(estimator.is_empty() && combine.is_empty(), "{label}");
                }
            }
        }
    }
    // 20 labels of the small and paper presets, 4 of the ablation
    assert_eq!(columns.len(), 24);
}
