//! The Rust side of the Python pusher's identity test (clients/python/pusher/tests): the rewards
//! the Rust program's learner is told (`R = -cost` of [`SimObjective`], the experiment's
//! objective) and the descriptors of a batch of weights, printed as one JSON object.
//!
//! Per dataset, the target is a task's library skill's descriptor (as `reprise learn --target`);
//! the batch is the ten library skills' means, six of them perturbed (`mu + 0.05 xi`, seeded), and
//! one weight vector the controller refuses (a failed rollout, the worst cost). Every `f64` is
//! printed with its bit pattern.
//!
//! ```text
//! cargo run -p reprise-sim --example pusher_reference
//! ```
#![allow(clippy::unwrap_used)] // an example: a failed unwrap is a failed run

use reprise_core::Rng;
use reprise_sim::eval::experiment::SimObjective;
use reprise_sim::learn::episodic::Objective;
use reprise_sim::sim::dataset::{self, Dataset};
use serde_json::{Value, json};

fn bits(xs: &[f64]) -> Value {
    json!(xs.iter().map(|x| x.to_bits()).collect::<Vec<_>>())
}

fn main() {
    let mut out = serde_json::Map::new();
    for (d, task) in [(Dataset::A, 3usize), (Dataset::B, 7)] {
        let lib = dataset::library_ref(d).unwrap();
        let mut rng = Rng::from_seed(0x9E7);
        let mut ws: Vec<_> = lib.iter().map(|s| *s.promp.mean()).collect();
        for i in 0..6 {
            let mut w = ws[i];
            for x in w.iter_mut() {
                *x += 0.05 * rng.gaussian();
            }
            ws.push(w);
        }
        let mut refused = ws[0];
        refused[4] = 2e6;
        ws.push(refused);
        let target = lib[task - 1].descriptor;
        let outcomes = SimObjective::new(d, target).evaluate(&ws);
        let rewards: Vec<f64> = outcomes.iter().map(|o| -o.cost).collect();
        let rollouts = SimObjective::new(d, target).scene().rollout_batch(&ws);
        let descriptors: Vec<f64> = rollouts
            .iter()
            .flat_map(|r| r.descriptor())
            .flatten()
            .collect();
        let weights: Vec<f64> = ws.iter().flat_map(|w| w.iter().copied()).collect();
        out.insert(
            d.to_string(),
            json!({
                "task": task,
                "weights_bits": bits(&weights),
                "rewards_bits": bits(&rewards),
                "descriptors_bits": bits(&descriptors),
                "failed": outcomes.iter().map(|o| o.failed).collect::<Vec<_>>(),
            }),
        );
    }
    println!("{}", Value::Object(out));
}
