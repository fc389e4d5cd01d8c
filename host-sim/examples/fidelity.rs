//! How closely each library skill's executed cylinder path follows its intended (scripted) path:
//! maximum, mean and final deviation at the descriptor samples, and the distance the cylinder moved
//! against the task's length. The numbers behind the `sim_library` thresholds
//! (`docs/simulation.md`); uses only the simulation's public API.
//!
//! ```text
//! cargo run --release -p reprise-sim --example fidelity
//! ```
#![allow(clippy::unwrap_used)] // an example: a failed unwrap is a failed run

use reprise_sim::sim::dataset::{self, Dataset};
use reprise_sim::sim::rollout::Scene;

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

fn main() {
    println!("dataset,task,max_dev_m,mean_dev_m,final_dev_m,moved_m,length_m");
    for d in Dataset::ALL {
        let lib = dataset::library_ref(d).unwrap();
        let scene = Scene::new(d);
        for (skill, task) in lib.iter().zip(dataset::tasks(d)) {
            let r = scene.rollout(skill.promp.mean());
            let want = task.intended_descriptor(d);
            let devs: Vec<f64> = want
                .iter()
                .zip(&r.object)
                .map(|(a, b)| dist(*a, *b))
                .collect();
            let max = devs.iter().copied().fold(0.0, f64::max);
            let mean = devs.iter().sum::<f64>() / devs.len() as f64;
            let moved = dist(r.object[0], r.object[r.object.len() - 1]);
            println!(
                "{d},{},{max:.4},{mean:.4},{:.4},{moved:.4},{:.2}",
                task.id,
                devs[devs.len() - 1],
                task.length
            );
        }
    }
}
