"""The paper's Rapier pusher (Reprise): batches of rollouts of given ProMP weights, in parallel.

A 3-joint planar arm with 6 basis functions per joint (18 weights, joint-major) pushes a cylinder
across a table: 1250 ticks of 4 ms. Rewards are what the Rust program's learner is told,
``-(a r_T + b r_p)``; results are bit-identical for any thread count.
"""

from typing import Optional, Tuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]

JOINTS: int  # 3
BASIS: int  # 6 basis functions per joint
WEIGHTS: int  # 18
TICKS: int  # 1250
TICK_S: float  # 0.004
DURATION_S: float  # 5.0
DESCRIPTOR_POINTS: int  # 125: the cylinder's centre every 10 ticks
TASKS: int  # 10 per dataset
__version__: str

def rollouts(
    weights: ArrayLike,
    dataset: str,
    task: Optional[int] = None,
    target: Optional[ArrayLike] = None,
    threads: Optional[int] = None,
) -> Tuple[Array, Array, NDArray[np.bool_]]:
    """weights (n, 18), dataset "A" or "B", task 1-10 or target (125, 2), threads 1-1024 (default:
    all cores) -> rewards (n,), descriptors (n, 125, 2), failed (n,) bool"""

def library(dataset: str) -> Tuple[Array, Array, Array]:
    """-> means (10, 18), covs (10, 18, 18), descriptors (10, 125, 2); row i is task i + 1"""

def failed_reward(dataset: str) -> float:
    """the reward of a failed rollout on the dataset"""

def reward_weights(dataset: str) -> Tuple[float, float]:
    """(a, b) of the reward -(a r_T + b r_p) on the dataset"""
