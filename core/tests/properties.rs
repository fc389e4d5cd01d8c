//! Property tests of the core's numerical invariants (proptest from fixed seeds; `REPRISE_PROPTEST_SEED` runs
//! fresh ones, see `core/src/testing.rs`).
#![allow(clippy::unwrap_used)] // test helpers on fixed, valid inputs

use nalgebra::{SMatrix, SVector, Vector1, Vector2};
use proptest::prelude::*;

#[path = "../src/testing.rs"]
mod testing;
use reprise_core::linalg::is_spd;
use reprise_core::promp::{evaluate, fit_weights, weight_statistics};
use reprise_core::{
    Basis, CovarianceEstimator, Library, MvNormal, ProMp, Rng, Skill, reps, transfer,
};

type P3 = ProMp<f64, 3, 6, 18>;

fn basis() -> Basis<f64, 6> {
    Basis::with_default_width(5.0).unwrap()
}

fn random_weights(rng: &mut Rng, scale: f64) -> SVector<f64, 18> {
    SVector::from_fn(|_, _| scale * rng.gaussian())
}

fn random_spd(rng: &mut Rng, scale: f64) -> SMatrix<f64, 18, 18> {
    let a = SMatrix::<f64, 18, 18>::from_fn(|_, _| rng.gaussian());
    let mut c = a * a.transpose() * (scale / 18.0);
    reprise_core::linalg::symmetrise_with_floor(&mut c, 1e-6);
    c
}

fn demo_of(b: &Basis<f64, 6>, w: &SVector<f64, 18>, n: usize) -> Vec<SVector<f64, 3>> {
    (0..n)
        .map(|i| evaluate::<f64, 3, 6, 18>(b, w, i as f64 / (n - 1) as f64).position)
        .collect()
}

proptest! {
    #![proptest_config(testing::seeded(64, 0x5EED))]

    /// Trajectories generated from known weights are fitted back to within 1e-6 rad per weight with
    /// lambda = 1e-10 (the ridge biases the estimate by about lambda |w| / eig_min(Psi^T Psi)); with
    /// the default lambda = 1e-6 the bound is 1e-3.
    #[test]
    fn fit_recovers_known_weights(seed in any::<u64>(), n in 50usize..400) {
        let mut rng = Rng::from_seed(seed);
        let w = random_weights(&mut rng, 1.0);
        let b = basis();
        let demo = demo_of(&b, &w, n);
        let fitted = fit_weights::<f64, 3, 6, 18>(&b, &demo, 1e-10).unwrap();
        prop_assert!((fitted - w).amax() < 1e-6, "max error {}", (fitted - w).amax());
        let fitted = fit_weights::<f64, 3, 6, 18>(&b, &demo, 1e-6).unwrap();
        prop_assert!((fitted - w).amax() < 1e-3, "max error {}", (fitted - w).amax());
    }

    /// Fitting M demonstrations always yields an SPD covariance (even M = 1, M < D).
    #[test]
    fn fitted_covariance_is_spd(seed in any::<u64>(), m in 1usize..25) {
        let mut rng = Rng::from_seed(seed);
        let b = basis();
        let base = random_weights(&mut rng, 1.0);
        let demos: Vec<Vec<SVector<f64, 3>>> = (0..m)
            .map(|_| demo_of(&b, &(base + random_weights(&mut rng, 0.05)), 60))
            .collect();
        let refs: Vec<&[SVector<f64, 3>]> = demos.iter().map(Vec::as_slice).collect();
        let p = P3::fit(b, &refs, 1e-6, &CovarianceEstimator::MaximumLikelihood { floor: 1e-6 }, 1e-4).unwrap();
        prop_assert!(is_spd(p.cov()));
    }

    /// Conditioning on a via-point keeps Sigma_w SPD, and pulls the mean through the via-point when
    /// its variance is small. The variance is drawn log-uniformly over 1e-8 .. 1, so that the
    /// small-variance branch binds in a quarter of the cases (drawn uniformly, `var < 1e-6` had a
    /// chance of 1e-6 per case and never ran).
    #[test]
    fn conditioning_keeps_spd_and_hits_via_point(seed in any::<u64>(), z in 0.0f64..=1.0, log_var in -8.0f64..0.0) {
        let var = 10f64.powf(log_var);
        let mut rng = Rng::from_seed(seed);
        let mut p = P3::new(basis(), random_weights(&mut rng, 1.0), random_spd(&mut rng, 0.1), 1e-6).unwrap();
        let y = SVector::<f64, 3>::from_fn(|_, _| rng.gaussian());
        let before = (p.mean_at(z).position - y).norm();
        // The prior's trajectory covariance at z without the observation noise, S = Phi^T Sigma Phi.
        let s = p.variance_at(z) - SMatrix::<f64, 3, 3>::identity() * p.obs_var();
        let s_min = s.symmetric_eigen().eigenvalues.min();
        p.condition(z, &y, &(SMatrix::identity() * var), 1e-9).unwrap();
        prop_assert!(is_spd(p.cov()));
        let after = (p.mean_at(z).position - y).norm();
        // The residual is R (S + R)^-1 (y - Phi^T mu) with R = var I, whose largest gain is
        // var / (var + s_min): the exact bound, not a margin.
        let bound = var / (var + s_min) * before;
        prop_assert!(after <= bound * (1.0 + 1e-6) + 1e-12, "before {before} after {after} bound {bound}");
    }

    /// REPS against an independent reference: the weights recomputed from the returns and the
    /// reported `eta` alone, `p_i = exp((R_i - R_max) / eta) / sum_k exp((R_k - R_max) / eta)`, give
    /// the reported mean (`sum p_i theta_i`) and covariance (`sum p_i (theta_i - mu')(theta_i - mu')^T`
    /// plus the floor), and their KL to the uniform weighting equals the reported KL, never exceeds
    /// epsilon and, when the bound is active (the bisection ran), equals epsilon. Returns span 20
    /// orders of magnitude, so an `eta` reported in the wrong units cannot pass.
    #[test]
    fn reps_matches_the_weights_recomputed_from_eta(seed in any::<u64>(), eps in 0.01f64..3.0, n in 2usize..100, spread in -300i32..300) {
        let mut rng = Rng::from_seed(seed);
        let scale = 10f64.powi(spread / 30);
        let samples: Vec<SVector<f64, 18>> = (0..n).map(|_| random_weights(&mut rng, 1.0)).collect();
        let returns: Vec<f64> = (0..n).map(|_| scale * rng.gaussian()).collect();
        let floor = 1e-6;
        let step = reps::update(&samples, &returns, eps, floor).unwrap();
        prop_assert!(step.eta > 0.0 && step.eta.is_finite());
        let r_max = returns.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let w: Vec<f64> = returns.iter().map(|r| ((r - r_max) / step.eta).exp()).collect();
        let total: f64 = w.iter().sum();
        let p: Vec<f64> = w.iter().map(|w| w / total).collect();
        let kl: f64 = p.iter().filter(|p| **p > 0.0).map(|p| p * (n as f64 * p).ln()).sum();
        prop_assert!((kl - step.kl).abs() <= 1e-9 * (1.0 + kl), "recomputed KL {kl} != reported {}", step.kl);
        prop_assert!(kl <= eps + 1e-9, "kl {kl} > eps {eps}");
        if step.iterations > 0 {
            prop_assert!((kl - eps).abs() <= 1e-6 * eps, "active bound: kl {kl}, eps {eps}");
        }
        let mean = samples.iter().zip(&p).fold(SVector::<f64, 18>::zeros(), |m, (s, p)| m + s * *p);
        prop_assert!((mean - step.mean).amax() <= 1e-12, "mean off by {:e}", (mean - step.mean).amax());
        let cov = samples.iter().zip(&p).fold(SMatrix::<f64, 18, 18>::zeros(), |c, (s, p)| c + (s - mean) * (s - mean).transpose() * *p);
        let diff = step.cov - cov - SMatrix::<f64, 18, 18>::identity() * floor;
        prop_assert!(diff.amax() <= 1e-12, "covariance off by {:e}", diff.amax());
        prop_assert!(is_spd(&step.cov));
    }

    /// Full transfer against the paper's formula written out: `Sigma_k` computed here from the
    /// selected skills (the moment-matched mixture, the average, or the average plus a share `p` of
    /// the spread of the means), and the result `s / max(Sigma_k) Sigma_k`: its largest entry is
    /// `s` and it is proportional to `Sigma_k`, wherever the largest entry sits (random covariances
    /// put it anywhere on the diagonal).
    #[test]
    fn full_transfer_is_sigma_k_scaled_to_s(seed in any::<u64>(), n in 1usize..=6, k_raw in 1usize..=6, s in 1e-3f64..10.0, pick in 0u8..=102) {
        // 0..=100: a blend of that many percent; 101: the mixture; 102: the average.
        let (rule, share) = match pick {
            101 => (transfer::Combine::Mixture, 1.0),
            102 => (transfer::Combine::Average, 0.0),
            p => (transfer::Combine::Blend { percent: p }, f64::from(p) / 100.0),
        };
        let mut rng = Rng::from_seed(seed);
        let b = Basis::<f64, 2>::with_default_width(1.0).unwrap();
        let mut lib = Library::<f64, 2, 2, 4, 1, 6>::new();
        let mut skills = Vec::new();
        for _ in 0..n {
            let mu = SVector::<f64, 4>::from_fn(|_, _| rng.gaussian());
            let a = SMatrix::<f64, 4, 4>::from_fn(|_, _| rng.gaussian() * (1.0 + rng.gaussian().abs()));
            let sigma = a * a.transpose() + SMatrix::identity() * 0.01;
            lib.push(Skill { promp: ProMp::new(b, mu, sigma, 0.0).unwrap(), descriptor: [[0.0, 0.0]] }).unwrap();
            skills.push((mu, sigma));
        }
        let selected: Vec<usize> = (0..1 + (k_raw - 1) % n).collect();
        let k = selected.len() as f64;
        let mu_k = selected.iter().fold(SVector::<f64, 4>::zeros(), |m, &i| m + skills[i].0) / k;
        let sigma_k = selected.iter().fold(SMatrix::<f64, 4, 4>::zeros(), |c, &i| {
            let d = skills[i].0 - mu_k;
            c + skills[i].1 + d * d.transpose() * share
        }) / k;
        let largest = sigma_k.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let got = transfer::full(&lib, &selected, s, rule).unwrap();
        let top = got.cov.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        prop_assert!((top / s - 1.0).abs() < 1e-12, "largest entry {top}, s {s}");
        let want = sigma_k * (s / largest);
        prop_assert!((got.cov - want).amax() <= 1e-12 * s, "not s / max(Sigma_k) Sigma_k: {:e}", (got.cov - want).amax());
        prop_assert!((got.mean - mu_k).amax() <= 1e-12);
    }

    /// No panic and a finite result for any finite returns, including huge and tied ones; returns
    /// whose range overflows `f64` (beyond +-9e307 on both sides) are refused with that cause.
    #[test]
    fn reps_never_panics_on_finite_input(returns in prop::collection::vec(prop::num::f64::NORMAL | prop::num::f64::ZERO, 1..40)) {
        let samples: Vec<SVector<f64, 2>> = (0..returns.len()).map(|i| Vector2::new(i as f64, 1.0)).collect();
        let (lo, hi) = returns.iter().fold((f64::MAX, f64::MIN), |(l, h), r| (l.min(*r), h.max(*r)));
        if !(hi - lo).is_finite() {
            prop_assert_eq!(reps::update(&samples, &returns, 1.0, 1e-6), Err(reps::RepsError::ReturnRangeOverflow));
            return Ok(());
        }
        let step = reps::update(&samples, &returns, 1.0, 1e-6).unwrap();
        prop_assert!(step.mean.iter().all(|v| v.is_finite()));
        prop_assert!(step.kl <= 1.0 + 1e-9);
    }

    /// k-NN returns exactly the first k of a brute-force stable sort by (Euclidean distance over
    /// both coordinates of every point, index).
    #[test]
    fn knn_equals_brute_force(seed in any::<u64>(), n in 1usize..=8, k_raw in 1usize..=8, ties in any::<bool>()) {
        let mut rng = Rng::from_seed(seed);
        let k = 1 + (k_raw - 1) % n;
        let b = Basis::<f64, 2>::with_default_width(1.0).unwrap();
        let p = ProMp::<f64, 1, 2, 2>::new(b, SVector::zeros(), SMatrix::identity(), 0.0).unwrap();
        let mut lib = Library::<f64, 1, 2, 2, 4, 8>::new();
        let mut descs = Vec::new();
        for i in 0..n {
            // with `ties`, skills come in identical pairs
            let src = if ties { i / 2 } else { i };
            let mut r = Rng::from_seed(seed ^ src as u64);
            let d: [[f64; 2]; 4] = core::array::from_fn(|_| [r.gaussian(), r.gaussian()]);
            descs.push(d);
            lib.push(Skill { promp: p.clone(), descriptor: d }).unwrap();
        }
        let q: [[f64; 2]; 4] = core::array::from_fn(|_| [rng.gaussian(), rng.gaussian()]);
        let got = transfer::knn(&lib, &q, k).unwrap();
        // The Euclidean distance written out, not `transfer::distance`.
        let euclid = |d: &[[f64; 2]; 4]| d.iter().zip(&q).map(|(a, b)| (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sum::<f64>().sqrt();
        let mut brute: Vec<(f64, usize)> = descs.iter().enumerate().map(|(i, d)| (euclid(d), i)).collect();
        brute.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let expect: Vec<usize> = brute.iter().take(k).map(|x| x.1).collect();
        prop_assert_eq!(got.as_slice(), expect.as_slice());
    }

    /// The sample mean and covariance of N(mu, Sigma) match within a statistical tolerance:
    /// with n = 20000 draws, mean errors are ~ sqrt(Sigma_ii / n) (bound: 5 standard errors) and
    /// covariance errors ~ sqrt((Sigma_ii Sigma_jj + Sigma_ij^2) / n) (bound: 6 standard errors).
    #[test]
    fn samples_match_the_distribution(seed in any::<u64>()) {
        let mut rng = Rng::from_seed(seed);
        let mu = SVector::<f64, 4>::from_fn(|_, _| rng.gaussian());
        let a = SMatrix::<f64, 4, 4>::from_fn(|_, _| rng.gaussian());
        let sigma = a * a.transpose() + SMatrix::identity() * 0.1;
        let dist = MvNormal::new(mu, &sigma).unwrap();
        let n = 20_000;
        let xs: Vec<SVector<f64, 4>> = (0..n).map(|_| dist.sample(&mut rng)).collect();
        let m = xs.iter().fold(SVector::<f64, 4>::zeros(), |acc, x| acc + x) / n as f64;
        let c = xs.iter().fold(SMatrix::<f64, 4, 4>::zeros(), |acc, x| acc + (x - m) * (x - m).transpose()) / n as f64;
        for i in 0..4 {
            let se = (sigma[(i, i)] / n as f64).sqrt();
            prop_assert!((m[i] - mu[i]).abs() < 5.0 * se, "mean {i}");
            for j in 0..4 {
                let se = ((sigma[(i, i)] * sigma[(j, j)] + sigma[(i, j)].powi(2)) / n as f64).sqrt();
                prop_assert!((c[(i, j)] - sigma[(i, j)]).abs() < 6.0 * se, "cov {i},{j}");
            }
        }
    }

    /// Weight statistics of random finite weights are SPD; non-finite weights are an error.
    #[test]
    fn weight_statistics_spd(seed in any::<u64>(), m in 1usize..30) {
        let mut rng = Rng::from_seed(seed);
        let ws: Vec<SVector<f64, 18>> = (0..m).map(|_| random_weights(&mut rng, 3.0)).collect();
        let (_, cov) = weight_statistics(&ws, &CovarianceEstimator::MaximumLikelihood { floor: 1e-6 }).unwrap();
        prop_assert!(is_spd(&cov));
    }
}

/// On a quadratic, REPS moves its mean towards the optimum (30 iterations of 60 samples from
/// `N(0, I)`, the optimum drawn from `N(0, I)`), measured as `end / start` distance over 64 fixed
/// seeds. Over 3,000 other seeds the worst 18-D ratio was 0.72 (median 0.46; the covariance shrinks
/// before the mean arrives) and the 2-D median 1e-5 with a heavy tail (99.9th percentile 0.02, worst
/// 0.34: a run whose covariance collapsed early). So each run must get closer (18-D: below 0.9, 2-D:
/// below 0.5), and the medians must stay near what is measured: 18-D below 0.6, 2-D below 1e-4.
#[test]
fn reps_mean_moves_toward_best_samples() {
    fn run<const D: usize>(rng: &mut Rng, iters: usize) -> f64 {
        let target = SVector::<f64, D>::from_fn(|_, _| rng.gaussian());
        let mut mean = SVector::<f64, D>::zeros();
        let mut cov = SMatrix::<f64, D, D>::identity();
        let start = (mean - target).norm();
        for _ in 0..iters {
            let dist = MvNormal::new(mean, &cov).unwrap();
            let samples: Vec<SVector<f64, D>> = (0..60).map(|_| dist.sample(rng)).collect();
            let returns: Vec<f64> = samples
                .iter()
                .map(|s| -(s - target).norm_squared())
                .collect();
            let step = reps::update(&samples, &returns, 0.5, 1e-8).unwrap();
            mean = step.mean;
            cov = step.cov;
        }
        (mean - target).norm() / start
    }
    let (mut r18, mut r2) = (Vec::new(), Vec::new());
    for seed in 0..64u64 {
        let mut rng = Rng::from_seed(0x5EED_0000 + seed);
        r18.push(run::<18>(&mut rng, 30));
        r2.push(run::<2>(&mut rng, 30));
    }
    assert!(r18.iter().all(|r| *r < 0.9), "18-D ratios {r18:?}");
    assert!(r2.iter().all(|r| *r < 0.5), "2-D ratios {r2:?}");
    r18.sort_by(f64::total_cmp);
    r2.sort_by(f64::total_cmp);
    let (m18, m2) = (r18[32], r2[32]);
    println!("median end / start: 18-D {m18}, 2-D {m2}");
    assert!(m18 < 0.6, "18-D median ratio {m18}");
    assert!(m2 < 1e-4, "2-D median ratio {m2}");
}

#[test]
fn non_finite_inputs_are_clear_errors() {
    let s: Vec<SVector<f64, 2>> = vec![Vector2::new(0.0, 0.0), Vector2::new(1.0, 1.0)];
    assert_eq!(
        reps::update(&s, &[0.0, f64::NAN], 0.5, 1e-6),
        Err(reps::RepsError::NonFiniteReturn { index: 1 })
    );
    let bad = vec![Vector2::new(0.0, f64::INFINITY), Vector2::new(1.0, 1.0)];
    assert_eq!(
        reps::update(&bad, &[0.0, 1.0], 0.5, 1e-6),
        Err(reps::RepsError::NonFiniteSample { index: 0 })
    );
    assert_eq!(
        reps::update(&s, &[0.0], 0.5, 1e-6),
        Err(reps::RepsError::LengthMismatch {
            samples: 2,
            returns: 1
        })
    );
    assert_eq!(
        reps::update::<f64, 2>(&[], &[], 0.5, 1e-6),
        Err(reps::RepsError::Empty)
    );
    let b = basis();
    let mut w = SVector::<f64, 18>::zeros();
    w[3] = f64::NAN;
    assert_eq!(
        P3::new(b, w, SMatrix::identity(), 0.0),
        Err(reprise_core::PrompError::NonFinite)
    );
    let demo = vec![SVector::<f64, 3>::new(0.0, f64::NAN, 0.0); 10];
    assert_eq!(
        fit_weights::<f64, 3, 6, 18>(&b, &demo, 1e-6),
        Err(reprise_core::PrompError::NonFinite)
    );
    let mut not_pd = SMatrix::<f64, 18, 18>::identity();
    not_pd[(0, 0)] = -1.0;
    assert!(MvNormal::new(SVector::<f64, 18>::zeros(), &not_pd).is_err());
}

#[test]
fn equal_returns_give_uniform_weights() {
    let s: Vec<SVector<f64, 1>> = (0..4).map(|i| Vector1::new(i as f64)).collect();
    let step = reps::update(&s, &[2.0f64; 4], 0.5, 0.0).unwrap();
    assert_eq!(step.mean[0], 1.5);
    assert_eq!(step.kl, 0.0);
    assert!(step.eta.is_infinite());
    // uniform ML variance of 0,1,2,3 is 1.25
    assert!((step.cov[(0, 0)] - 1.25).abs() < 1e-15);
}

/// Golden: one REPS update on fixed inputs, a pure determinism pin: it says that the bits changed,
/// not what is right (that is `reps_matches_the_weights_recomputed_from_eta`). Produced by running
/// this update and printing the bit patterns (the failure message prints them); if the REPS maths or
/// the random stream change on purpose, check the behavioural tests first, then copy the new bits.
#[test]
fn golden_reps_update() {
    let mut rng = Rng::from_seed(2024);
    let samples: Vec<SVector<f64, 18>> = (0..60).map(|_| random_weights(&mut rng, 1.0)).collect();
    let returns: Vec<f64> = samples
        .iter()
        .map(|s| -(s.add_scalar(-0.5)).norm_squared())
        .collect();
    let step = reps::update(&samples, &returns, 0.5, 1e-6).unwrap();
    let got = [
        step.mean[0].to_bits(),
        step.cov[(0, 1)].to_bits(),
        step.eta.to_bits(),
        step.kl.to_bits(),
    ];
    assert_eq!(
        got, GOLDEN_REPS,
        "REPS golden changed: {got:?} (eta {}, kl {})",
        step.eta, step.kl
    );
}
const GOLDEN_REPS: [u64; 4] = [
    4599482539780896304,
    4598078267887187526,
    4617981410863904215,
    4602678819172187688,
];

/// Golden: one ProMP mean evaluation in f32 (the firmware's type) and f64, against a value derived
/// by hand: with all weights of joint j equal to c_j, the position is c_j at every phase (sum psi = 1)
/// and the velocity is 0.
#[test]
fn golden_promp_evaluation() {
    let b32 = Basis::<f32, 6>::with_default_width(5.0).unwrap();
    let w = SVector::<f32, 18>::from_fn(|i, _| [0.25f32, -0.5, 1.0][i / 6]);
    let s = evaluate::<f32, 3, 6, 18>(&b32, &w, 0.4);
    for j in 0..3 {
        assert!((s.position[j] - [0.25f32, -0.5, 1.0][j]).abs() < 1e-6);
        assert!(s.velocity[j].abs() < 1e-6);
    }
    let w = SVector::<f32, 18>::from_fn(|i, _| 0.1 * i as f32);
    let s = evaluate::<f32, 3, 6, 18>(&b32, &w, 0.4);
    let got = [
        s.position[0].to_bits(),
        s.position[2].to_bits(),
        s.velocity[1].to_bits(),
    ];
    assert_eq!(
        got, GOLDEN_EVAL,
        "ProMP evaluation golden changed: {got:?} ({:?})",
        s
    );
}
// Hand check of these values: joint 0's weights rise linearly 0.0 .. 0.5, so the normalised basis
// interpolates to about 0.2 at z = 0.4 (0.20134) with a slope of about 0.5 per unit phase, i.e.
// 0.1 rad/s over T = 5 s (0.09601).
const GOLDEN_EVAL: [u32; 3] = [1045310203, 1068719865, 1036296324];

/// The seed reaches the update: two seeds give different samples, hence different updates. (That one
/// seed gives one result is what the goldens pin; comparing a pure function's result with itself
/// proves nothing and is not done.)
#[test]
fn the_seed_reaches_the_update() {
    let run = |seed| {
        let mut rng = Rng::from_seed(seed);
        let d = MvNormal::new(SVector::<f64, 18>::zeros(), &SMatrix::identity()).unwrap();
        let xs: Vec<SVector<f64, 18>> = (0..60).map(|_| d.sample(&mut rng)).collect();
        let r: Vec<f64> = xs.iter().map(|x| -x.norm()).collect();
        let s = reps::update(&xs, &r, 0.5, 1e-6).unwrap();
        s.mean
            .iter()
            .chain(s.cov.iter())
            .map(|v| v.to_bits())
            .collect::<Vec<_>>()
    };
    assert_ne!(run(9), run(10));
}
