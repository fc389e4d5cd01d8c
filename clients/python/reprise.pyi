"""Type stubs of the native module `reprise` (clients/python/src). Array shapes are in the
docstrings of the module itself (`help(reprise.ProMP)`)."""

from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
Array = npt.NDArray[np.float64]

MAX_WEIGHTS: int
__version__: str

class Rng:
    """The core's PRNG (PCG32, Box-Muller): the Rust stream bit for bit."""
    def __init__(self, seed: int, stream: Optional[int] = None) -> None: ...
    def next_u32(self) -> int: ...
    def uniform(self, n: int) -> Array:
        """shape (n,), in (0, 1]"""
    def normal(self, n: int) -> Array:
        """shape (n,)"""

class ProMP:
    """A ProMP over n_dims joints (1-8) with n_weights_per_dim basis functions (4-16) each."""
    def __init__(
        self,
        n_dims: int,
        n_weights_per_dim: int = 10,
        width: Optional[float] = None,
        duration: float = 1.0,
        obs_var: float = 0.0,
    ) -> None: ...
    @property
    def n_dims(self) -> int: ...
    @property
    def n_weights_per_dim(self) -> int: ...
    @property
    def n_weights(self) -> int: ...
    @property
    def width(self) -> float: ...
    @property
    def duration(self) -> float: ...
    @property
    def obs_var(self) -> float: ...
    @property
    def centers(self) -> Array:
        """shape (n_weights_per_dim,)"""
    @property
    def weight_mean(self) -> Array:
        """shape (n_weights,)"""
    @property
    def weight_cov(self) -> Array:
        """shape (n_weights, n_weights)"""
    def basis(self, T: ArrayLike) -> Tuple[Array, Array]:
        """T (n_steps,) -> psi, dpsi, each (n_steps, n_weights_per_dim)"""
    def from_weight_distribution(self, mean: ArrayLike, cov: ArrayLike) -> "ProMP":
        """mean (n_weights,), cov (n_weights, n_weights); returns self"""
    def weights(self, T: ArrayLike, Y: ArrayLike, lmbda: float = 1e-6) -> Array:
        """T (n_steps,), Y (n_steps, n_dims) -> (n_weights,)"""
    def imitate(
        self,
        Ts: Optional[ArrayLike],
        Ys: Union[ArrayLike, Sequence[ArrayLike]],
        lmbda: float = 1e-6,
        covariance: str = "maximum_likelihood",
        floor: float = 1e-6,
        prior_weight: float = 8.0,
        prior_variance: float = 0.01,
    ) -> "ProMP":
        """Ts (n_demos, n_steps) or None, Ys (n_demos, n_steps, n_dims); returns self"""
    def trajectory_from_weights(self, T: ArrayLike, weights: ArrayLike) -> Array:
        """T (n_steps,), weights (n_weights,) -> (n_steps, n_dims)"""
    def mean_trajectory(self, T: ArrayLike) -> Array:
        """T (n_steps,) -> (n_steps, n_dims)"""
    def mean_velocities(self, T: ArrayLike) -> Array:
        """T (n_steps,) -> (n_steps, n_dims), per second"""
    def var_trajectory(self, T: ArrayLike) -> Array:
        """T (n_steps,) -> (n_steps, n_dims)"""
    def var_velocities(self, T: ArrayLike) -> Array:
        """T (n_steps,) -> (n_steps, n_dims)"""
    def cov_positions(self, T: ArrayLike) -> Array:
        """T (n_steps,) -> (n_steps, n_dims, n_dims)"""
    def cov_trajectory(self, T: ArrayLike) -> Array:
        """T (n_steps,) -> (n_dims * n_steps, n_dims * n_steps), joint-major"""
    def condition_position(
        self,
        y_mean: ArrayLike,
        y_cov: Optional[ArrayLike] = None,
        t: float = 0.0,
        t_max: Optional[float] = None,
        floor: float = 1e-6,
    ) -> "ProMP":
        """y_mean (n_dims,), y_cov (n_dims, n_dims); returns a new ProMP"""
    def sample_weights(self, n_samples: int, random_state: Union[Rng, int]) -> Array:
        """-> (n_samples, n_weights)"""
    def sample_trajectories(
        self, T: ArrayLike, n_samples: int, random_state: Union[Rng, int]
    ) -> Array:
        """T (n_steps,) -> (n_samples, n_steps, n_dims)"""
    def to_blob(self, robot: str) -> bytes:
        """the firmware blob of the mean for a robot file"""

class Learner:
    """Episodic REPS by ask/tell; bit-identical to the Rust learner for the same seed and rewards."""
    def __init__(
        self,
        mean: ArrayLike,
        cov: ArrayLike,
        iterations: int = 100,
        samples: int = 20,
        epsilon: float = 0.5,
        floor: float = 1e-8,
        seed: int = 0,
        stop: Optional[Tuple[int, float]] = None,
        failed_reward: Optional[float] = None,
        checkpoint: Optional[Union[str, PathLike[str]]] = None,
        fingerprint: str = "python",
        progress: bool = True,
        learner: str = "reps",
    ) -> None: ...
    @staticmethod
    def from_state(
        state: str,
        iterations: int = 100,
        samples: int = 20,
        epsilon: float = 0.5,
        floor: float = 1e-8,
        seed: int = 0,
        stop: Optional[Tuple[int, float]] = None,
        failed_reward: Optional[float] = None,
        checkpoint: Optional[Union[str, PathLike[str]]] = None,
        progress: bool = True,
        learner: str = "reps",
    ) -> "Learner": ...
    def ask(self) -> Array:
        """-> (samples, n_weights); (0, n_weights) for the final evaluation"""
    def tell(self, rewards: ArrayLike, mean_reward: float) -> None:
        """rewards (samples,), NaN = failed episode"""
    @property
    def mean(self) -> Array:
        """shape (n_weights,)"""
    @property
    def cov(self) -> Array:
        """shape (n_weights, n_weights)"""
    @property
    def n_weights(self) -> int: ...
    @property
    def iteration(self) -> int: ...
    @property
    def is_final(self) -> bool: ...
    @property
    def done(self) -> bool: ...
    @property
    def stopped_early(self) -> bool: ...
    @property
    def final_reward(self) -> Optional[float]: ...
    @property
    def records(self) -> List[Dict[str, Any]]: ...
    @property
    def config(self) -> Dict[str, Any]: ...
    def state(self) -> str: ...
    def save(self, path: Union[str, PathLike[str]]) -> None: ...

def knn(descriptors: ArrayLike, query: ArrayLike, k: int) -> npt.NDArray[np.int64]:
    """descriptors (n_skills, n_points, 2), query (n_points, 2) -> (k,) nearest first"""

def partial_transfer(skills: Sequence[ProMP], selected: Sequence[int], scale: float) -> Tuple[Array, Array]:
    """-> mean (n_weights,), cov (n_weights, n_weights) = scale I"""

def full_transfer(
    skills: Sequence[ProMP],
    selected: Sequence[int],
    scale: float,
    combine: Union[None, str, int] = None,
) -> Tuple[Array, Array]:
    """combine: "mixture" (default), "average" or a percentage 0-100 -> mean, cov"""

def baseline_start(skills: Sequence[ProMP], mu_r: ArrayLike, scale: float) -> Tuple[Array, Array]:
    """mu_r (n_weights,) -> mean, cov = scale I"""
