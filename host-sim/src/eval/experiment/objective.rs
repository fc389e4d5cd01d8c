//! The simulated objective ([`SimObjective`]): a batch of weights through the pusher's rollouts
//! and reward, a [`crate::learn`] objective.
//!
//! **May use:** [`crate::sim`], [`crate::learn`], the crate's shapes.

use crate::learn::episodic::{Objective, Outcome};
use crate::sim::dataset::Dataset;
use crate::sim::reward::Reward;
use crate::sim::rollout::Scene;
use crate::{HostDescriptor, HostWeights, WEIGHTS};

/// The simulated objective: cost of the rollout of each weight vector against the target descriptor.
pub struct SimObjective {
    scene: Scene,
    reward: Reward,
    target: HostDescriptor,
}

impl SimObjective {
    /// The objective of learning `target` on `dataset`.
    pub fn new(dataset: Dataset, target: HostDescriptor) -> Self {
        Self {
            scene: Scene::new(dataset),
            reward: Reward::for_dataset(dataset),
            target,
        }
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }
}

impl Objective<WEIGHTS> for SimObjective {
    fn evaluate(&self, ws: &[HostWeights]) -> Vec<Outcome> {
        self.scene
            .rollout_batch(ws)
            .iter()
            .map(|r| Outcome {
                cost: self.reward.cost(&self.target, r),
                failed: r.failed,
            })
            .collect()
    }
}
