//! The reference the Python module is checked against (`clients/python/tests/test_rust_identity.py`
//! runs this example and compares): a learner run on a fixed objective, with failed episodes, whose
//! checkpoint it writes; weight samples of a fixed ProMP; and the first numbers of two PRNG streams.
//!
//! ```sh
//! cargo run -p reprise-learn --example reference_run -- OUT_DIR   # writes OUT_DIR/checkpoint.json
//! ```
//!
//! It prints one JSON object: `checkpoint` (the file), `promp_samples`, `gaussians`,
//! `stream_gaussians`. The Python test computes the same objective with the same float operations
//! (`-sum_i (w_i - c_i)^2`, `c_i = 0.1 (i + 1)`, left to right), marks the same episodes as failed
//! with NaN, and must get the same checkpoint file byte for byte.

use anyhow::{Context, Result};
use nalgebra::{SMatrix, SVector};
use reprise_core::{Basis, ProMp, Rng, TransferInit};
use reprise_learn::{Algorithm, Ask, Config, Learner, Tell};

/// Weights of the reference run.
const D: usize = 5;

fn reward(w: &SVector<f64, D>) -> f64 {
    let mut s = 0.0;
    for (i, x) in w.iter().enumerate() {
        let d = x - 0.1 * (i + 1) as f64;
        s += d * d;
    }
    -s
}

/// Sample `k` of iteration `it` fails on every third iteration, at index `it % samples`.
fn fails(it: usize, k: usize, samples: usize) -> bool {
    it % 3 == 1 && k == it % samples
}

fn main() -> Result<()> {
    let out = std::env::args()
        .nth(1)
        .context("usage: reference_run OUT_DIR")?;
    let out = std::path::Path::new(&out);
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let checkpoint = out.join("checkpoint.json");

    let config = Config {
        iterations: 12,
        samples: 8,
        epsilon: 0.5,
        floor: 1e-8,
        seed: 11,
        stop: None,
        learner: Algorithm::Reps,
    };
    let init = TransferInit {
        mean: SVector::<f64, D>::zeros(),
        cov: SMatrix::<f64, D, D>::identity() * 0.5,
    };
    let mut learner = Learner::new(&init, config, "python-reference")?;
    while let Some(ask) = learner.ask()? {
        let tell = match ask {
            Ask::Iteration {
                iteration,
                samples,
                mean,
            } => {
                // a failed episode is told as the worst finite reward of its tell (samples and mean)
                let mut returns: Vec<Option<f64>> = samples
                    .iter()
                    .enumerate()
                    .map(|(k, w)| (!fails(iteration, k, config.samples)).then(|| reward(w)))
                    .collect();
                let mean_return = reward(&mean);
                let failed = returns.iter().filter(|r| r.is_none()).count();
                let worst = returns
                    .iter()
                    .flatten()
                    .copied()
                    .fold(mean_return, f64::min);
                let filled: Vec<f64> = returns.drain(..).map(|r| r.unwrap_or(worst)).collect();
                Tell::Iteration {
                    iteration,
                    returns: filled,
                    mean_return,
                    failed,
                }
            }
            Ask::Final { mean } => Tell::Final {
                mean_return: reward(&mean),
            },
        };
        learner.tell(&tell)?;
        learner.save(&checkpoint)?;
    }

    let mean = SVector::<f64, 8>::from_fn(|i, _| 0.1 * i as f64);
    let cov = SMatrix::<f64, 8, 8>::from_fn(|i, j| if i == j { 0.06 } else { 0.01 });
    let promp = ProMp::<f64, 2, 4, 8>::new(Basis::with_default_width(1.0)?, mean, cov, 0.0)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let sampler = promp.sampler().map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut rng = Rng::from_seed(5);
    let samples: Vec<Vec<f64>> = (0..3)
        .map(|_| sampler.sample(&mut rng).iter().copied().collect())
        .collect();
    let mut a = Rng::from_seed(7);
    let mut b = Rng::with_stream(7, 3);
    let report = serde_json::json!({
        "checkpoint": checkpoint.display().to_string(),
        "promp_samples": samples,
        "gaussians": (0..6).map(|_| a.gaussian()).collect::<Vec<_>>(),
        "stream_gaussians": (0..4).map(|_| b.gaussian()).collect::<Vec<_>>(),
    });
    println!("{report}");
    Ok(())
}
