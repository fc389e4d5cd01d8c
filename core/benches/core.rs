//! Criterion benches of the core's hot operations: one ProMP mean evaluation (3 joints x 6 basis,
//! f32), one REPS update (60 samples of 18 parameters, f64), one k-NN query over a full library.
//!
//! `cargo bench -p reprise-core --bench core`
#![allow(clippy::unwrap_used)] // bench set-up on fixed, valid inputs

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{SMatrix, SVector};
use reprise_core::{Basis, Library, ProMp, Rng, Skill, reps, transfer};
use std::hint::black_box;

fn promp_eval(c: &mut Criterion) {
    let basis = Basis::<f32, 6>::with_default_width(5.0).unwrap();
    let mean = SVector::<f32, 18>::from_fn(|i, _| 0.05 * i as f32);
    let promp = ProMp::<f32, 3, 6, 18>::new(basis, mean, SMatrix::identity(), 0.0).unwrap();
    c.bench_function("promp_mean_at_3x6_f32", |b| {
        b.iter(|| promp.mean_at(black_box(0.37f32)))
    });
}

fn reps_update(c: &mut Criterion) {
    let mut rng = Rng::from_seed(1);
    let samples: Vec<SVector<f64, 18>> = (0..60)
        .map(|_| SVector::from_fn(|_, _| rng.gaussian()))
        .collect();
    let returns: Vec<f64> = samples.iter().map(|s| -s.norm_squared()).collect();
    c.bench_function("reps_update_60x18", |b| {
        b.iter(|| reps::update(black_box(&samples), black_box(&returns), 0.5, 1e-6).unwrap())
    });
}

fn knn(c: &mut Criterion) {
    let basis = Basis::<f64, 6>::with_default_width(5.0).unwrap();
    let promp =
        ProMp::<f64, 3, 6, 18>::new(basis, SVector::zeros(), SMatrix::identity(), 0.0).unwrap();
    let mut lib = Library::<f64, 3, 6, 18, 125, 16>::new();
    let mut rng = Rng::from_seed(2);
    for _ in 0..16 {
        let descriptor = core::array::from_fn(|_| [rng.gaussian(), rng.gaussian()]);
        lib.push(Skill {
            promp: promp.clone(),
            descriptor,
        })
        .unwrap();
    }
    let query = core::array::from_fn(|_| [rng.gaussian(), rng.gaussian()]);
    c.bench_function("knn_k2_library16_p125", |b| {
        b.iter(|| transfer::knn(black_box(&lib), black_box(&query), 2).unwrap())
    });
}

criterion_group!(benches, promp_eval, reps_update, knn);
criterion_main!(benches);
