//! The learner on another shape: a 7-joint arm, 5 basis functions per joint (35 weights), learning
//! to pass a joint-space via-point, starting from a skill transferred from a small library.
//!
//! ```text
//! cargo run --release -p reprise-sim --example via_point
//! ```
//!
//! 1. **Library.** Six tasks, each a via-point `v_k` the arm passes at phase 0.5 between a fixed start
//!    and end pose. Each skill is a ProMP fitted ([`ProMp::fit`]) to eight scripted demonstrations
//!    that miss the via-point by a few centiradians, its descriptor the hand's path (a planar 7-link
//!    arm, 16 points).
//! 2. **Transfer.** A new via-point, near tasks 2 and 3 but 0.1 rad off the library's line; k-NN ([`transfer::knn`], k = 2) on the hand path of its scripted
//!    movement picks two skills, and full transfer ([`transfer::full`]) makes the initial search
//!    distribution `(mu_k, 0.2 / max(Sigma_k) Sigma_k)`.
//! 3. **Learning.** The ask/tell [`Learner`] improves the analytic return
//!    `R(w) = -(|q_w(0.5) - v|^2 + |q_w(0) - start|^2 + |q_w(1) - end|^2)` (`q_w(z) = Phi_z^T w`, joint
//!    positions in rad) with 30 iterations of 20 samples, and prints the improvement.
//!
//! `cargo test -p reprise-sim --example via_point` (and so `cargo test --workspace`) runs the same
//! learning and requires the improvement.

use anyhow::{Context, Result};
use nalgebra::SVector;
use reprise_core::{Basis, CovarianceEstimator, Library, ProMp, Rng, Skill, promp, transfer};
use reprise_sim::learn::{Config, Learner};

const J: usize = 7;
const B: usize = 5;
const D: usize = J * B;
/// Descriptor points: the hand's position at 16 evenly spaced phases.
const P: usize = 16;
/// Library slots.
const N: usize = 8;
/// Link length of the planar arm (m).
const LINK: f64 = 0.15;
/// Movement duration (s).
const DURATION_S: f64 = 2.0;

type Joints = SVector<f64, J>;

fn start() -> Joints {
    Joints::from_fn(|j, _| 0.1 * j as f64)
}

fn end() -> Joints {
    Joints::from_fn(|j, _| 0.3 - 0.05 * j as f64)
}

/// The via-point of library task `k`, and of the new task (`k = None`).
fn via(k: Option<usize>) -> Joints {
    match k {
        Some(k) => {
            let a = k as f64;
            Joints::from_fn(|j, _| 0.4 + 0.15 * a - 0.04 * j as f64 * (a - 2.5))
        }
        // near tasks 2 and 3, 0.1 rad off the line of the library's via-points
        None => Joints::from_fn(|j, _| {
            let a = 2.4;
            let off = if j % 2 == 0 { 0.1 } else { -0.1 };
            0.4 + 0.15 * a - 0.04 * j as f64 * (a - 2.5) + off
        }),
    }
}

/// A scripted movement through `v` at phase 0.5: the straight line from start to end plus a sine
/// bump, scaled by `gain` (demonstrations vary it).
fn scripted(v: &Joints, z: f64, gain: f64) -> Joints {
    let line = start() * (1.0 - z) + end() * z;
    let mid = (start() + end()) * 0.5;
    line + (v - mid) * (gain * (std::f64::consts::PI * z).sin())
}

/// The hand of the planar 7-link arm in pose `q`.
fn hand(q: &Joints) -> [f64; 2] {
    let (mut x, mut y, mut angle) = (0.0, 0.0, 0.0);
    for qj in q.iter() {
        angle += qj;
        x += LINK * angle.cos();
        y += LINK * angle.sin();
    }
    [x, y]
}

/// The hand's path of a movement given as a function of the phase.
fn descriptor(q: impl Fn(f64) -> Joints) -> [[f64; 2]; P] {
    std::array::from_fn(|p| hand(&q(p as f64 / (P - 1) as f64)))
}

fn basis() -> Result<Basis<f64, B>> {
    Basis::with_default_width(DURATION_S).map_err(|e| anyhow::anyhow!("basis: {e}"))
}

/// The library: one ProMP per task, fitted to eight noisy demonstrations.
fn library() -> Result<Library<f64, J, B, D, P, N>> {
    let mut lib = Library::new();
    let mut rng = Rng::from_seed(2024);
    let ml = CovarianceEstimator::MaximumLikelihood { floor: 1e-6 };
    for k in 0..6 {
        let demos: Vec<Vec<Joints>> = (0..8)
            .map(|_| {
                // a demonstrator misses the via-point by a few centiradians per joint
                let gain = 1.0 + 0.05 * rng.gaussian();
                let v = via(Some(k)) + Joints::from_fn(|_, _| 0.05 * rng.gaussian());
                (0..50)
                    .map(|n| scripted(&v, n as f64 / 49.0, gain))
                    .collect()
            })
            .collect();
        let refs: Vec<&[Joints]> = demos.iter().map(Vec::as_slice).collect();
        let promp = ProMp::<f64, J, B, D>::fit(basis()?, &refs, 1e-6, &ml, 1e-4)
            .map_err(|e| anyhow::anyhow!("fitting skill {k}: {e}"))?;
        let mean = *promp.mean();
        let b = basis()?;
        let descriptor = descriptor(|z| promp::evaluate::<f64, J, B, D>(&b, &mean, z).position);
        lib.push(Skill { promp, descriptor })
            .map_err(|e| anyhow::anyhow!("library: {e}"))?;
    }
    Ok(lib)
}

/// The analytic return of weights `w` for the via-point `v` (higher is better, 0 at best).
fn reward(b: &Basis<f64, B>, v: &Joints, w: &SVector<f64, D>) -> f64 {
    let at = |z: f64| promp::evaluate::<f64, J, B, D>(b, w, z).position;
    -((at(0.5) - v).norm_squared()
        + (at(0.0) - start()).norm_squared()
        + (at(1.0) - end()).norm_squared())
}

/// What [`learn`] found.
struct Outcome {
    /// Library indices chosen by k-NN, nearest first.
    picked: Vec<usize>,
    /// Return of the transferred mean.
    start: f64,
    /// Return of the learned mean.
    learned: f64,
    /// Iterations run.
    iterations: usize,
}

/// Build the library, transfer, learn.
fn learn() -> Result<Outcome> {
    let lib = library()?;
    let target = via(None);
    let query = descriptor(|z| scripted(&target, z, 1.0));
    let picked = transfer::knn(&lib, &query, 2).map_err(|e| anyhow::anyhow!("k-NN: {e}"))?;
    let init = transfer::full(&lib, &picked, 0.2, transfer::Combine::Mixture)
        .map_err(|e| anyhow::anyhow!("transfer: {e}"))?;
    let config = Config {
        iterations: 30,
        samples: 20,
        epsilon: 0.5,
        floor: 1e-8,
        seed: 1,
        stop: None,
        learner: Default::default(),
    };
    let b = basis()?;
    let mut learner = Learner::<D>::new(&init, config, "via-point example")?;
    while let Some(ask) = learner.ask()? {
        learner.tell(&ask.evaluate(|w| reward(&b, &target, w)))?;
    }
    let state = learner.state();
    Ok(Outcome {
        picked: picked.to_vec(),
        start: state
            .records
            .first()
            .context("no iteration ran")?
            .reward_of_mean,
        learned: state.final_reward.context("no final reward")?,
        iterations: state.records.len(),
    })
}

fn main() -> Result<()> {
    let o = learn()?;
    println!(
        "7 joints x {B} basis functions ({D} weights): k-NN picked library skills {:?}",
        o.picked
    );
    println!(
        "return of the transferred mean {:.5}, after {} iterations {:.5}: {:.1} % of the error removed",
        o.start,
        o.iterations,
        o.learned,
        100.0 * (1.0 - o.learned / o.start)
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn transfer_then_learning_removes_most_of_the_error() {
        let o = super::learn().unwrap_or_else(|e| panic!("{e:#}"));
        // the nearest skills are the neighbours of the new via-point (between tasks 2 and 3)
        let mut picked = o.picked.clone();
        picked.sort_unstable();
        assert_eq!(picked, [2, 3]);
        assert!(o.start < 0.0);
        // at least 60 % of the squared error removed
        assert!(
            o.learned > 0.4 * o.start,
            "start {} learned {}",
            o.start,
            o.learned
        );
    }
}
