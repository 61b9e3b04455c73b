"""
lga_cpp._core: the compiled core of Latent Goal Analysis (Rolf & Asada)
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import scipy.sparse
import typing
__all__: list[str] = ['BilinearRewardModel', 'GoalBabbling', 'GoalSpaceProblem', 'HAND_RADIUS', 'LocalLinearMap', 'OBJECT_RADIUS', 'ObjectMotion', 'OnlineLGA', 'PlanarArm', 'QuadraticRewardModel', 'R6BReader', 'R6BWriter', 'R6B_N_FEATURES', 'REACHING_REWARD_NORMALISER', 'REACHING_SIGMA_DELTA_RATIO', 'ReachingExperiment', 'ReachingParams', 'RewardStatistics', 'SALIENCY_NORMALISER', 'SEGMENT_MARGIN', 'SaliencyReward', 'SceneRenderer', 'VisitPlan', 'numerical_rank', 'recommend_from_scores', 'recommend_linear', 'recommend_linear_many', 'recommend_low_rank_many', 'recommend_matches', 'ridge_penalty', 'solve_goal_space_lbfgs', 'solve_goal_space_paper', 'solve_min_norm', 'solve_statistics_min_norm']
class GoalBabbling:
    """
    Goal babbling of the inverse model g: latent goal x^* -> action a (a local linear map).
    
    ``action(goal)`` = clip(g(goal) + E_t(goal)) with the slowly varying exploratory linear map
    E_t(x) = A_t x + b_t (entries N(0, sigma^2), each step e <- nu (e + N(0, (0.1 sigma)^2)));
    ``train(x_hat, x_hat_prev, goal, goal_prev, a, a_prev)`` steps g toward a at x_hat with weight
    w = w_dir * w_eff. g starts as the constant ``home`` = (0, pi/4, pi/4). Radius default 0.06 (latent
    units; the paper's 0.15 is ``GoalBabbling.PAPER_RADIUS``, which the reaching experiment uses).
    ``lower``/``upper``: joint limits (None = unbounded).
    """
    DEFAULT_RADIUS: typing.ClassVar[float] = 0.06
    PAPER_RADIUS: typing.ClassVar[float] = 0.15
    __hash__: typing.ClassVar[None] = None
    @staticmethod
    def from_bytes(data: bytes) -> GoalBabbling:
        ...
    @staticmethod
    def weights(x_hat: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], x_hat_prev: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], goal: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], goal_prev: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], a: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], a_prev: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> tuple[float, float]:
        """
        (w_dir, w_eff before clipping)
        """
    def __copy__(self) -> GoalBabbling:
        ...
    def __deepcopy__(self, arg0: dict) -> GoalBabbling:
        ...
    def __eq__(self, arg0: GoalBabbling) -> bool:
        ...
    def __getstate__(self) -> bytes:
        ...
    def __init__(self, *, latent_dim: typing.SupportsInt | typing.SupportsIndex = 2, action_dim: typing.SupportsInt | typing.SupportsIndex = 3, radius: typing.SupportsFloat | typing.SupportsIndex = 0.06, eta: typing.SupportsFloat | typing.SupportsIndex = 0.02, sigma: typing.SupportsFloat | typing.SupportsIndex = 0.15, sigma_delta_ratio: typing.SupportsFloat | typing.SupportsIndex = 0.1, cutoff: typing.SupportsFloat | typing.SupportsIndex = 3.0, home: typing.Any = None, lower: typing.Any = None, upper: typing.Any = None, home_probability: typing.SupportsFloat | typing.SupportsIndex = 0.0, home_interval: typing.SupportsInt | typing.SupportsIndex = 25, home_steps: typing.SupportsInt | typing.SupportsIndex = 25, seed: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: bytes) -> None:
        ...
    def action(self, goal: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        clip(g(goal) + E_t(goal)); advances the noise process
        """
    def advance_noise(self) -> None:
        ...
    def inverse(self, goal: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
        """
        clip(g(goal)), noise-free (1-D goal or one per row)
        """
    def noise(self, goal: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        E_t(goal) = A_t goal + b_t
        """
    def replay(self, x_hat: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], x_hat_prev: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], goal: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], goal_prev: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], a: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], a_prev: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], passes: typing.SupportsInt | typing.SupportsIndex = 10, seed: typing.SupportsInt | typing.SupportsIndex = 0) -> float:
        """
        Consolidation of g: ``passes`` passes over the rows (one training pair each, with its
        predecessor), each pass in a fresh random order seeded by ``seed``, with the weights and the clip of
        ``train`` (no home-return override). Leaves the counters, ``last_w_*`` and the noise process alone.
        Returns the mean weight w.
        """
    def to_bytes(self) -> bytes:
        ...
    def train(self, x_hat: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], x_hat_prev: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], goal: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], goal_prev: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], a: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], a_prev: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> float:
        """
        weighted step of g toward a at x_hat; returns w = w_dir * w_eff
        """
    @property
    def action_dim(self) -> int:
        ...
    @property
    def eta(self) -> float:
        ...
    @property
    def home(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def last_w_dir(self) -> float:
        ...
    @property
    def last_w_eff(self) -> float:
        ...
    @property
    def latent_dim(self) -> int:
        ...
    @property
    def lower(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def model(self) -> ...:
        """
        copy of g (LocalLinearMap)
        """
    @property
    def n_actions(self) -> int:
        ...
    @property
    def n_clipped(self) -> int:
        """
        how often w_eff was clipped to 1
        """
    @property
    def n_models(self) -> int:
        ...
    @property
    def n_trained(self) -> int:
        ...
    @property
    def noise_matrix(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        A_t
        """
    @property
    def noise_offset(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        b_t
        """
    @property
    def radius(self) -> float:
        ...
    @property
    def returning_home(self) -> bool:
        ...
    @property
    def sigma(self) -> float:
        ...
    @property
    def upper(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class GoalSpaceProblem:
    """
    The n-dim problem of choosing X = v s^2 v^T (docs/design/lga_batch.md §3):
    E(X) = N(A + D X^-1 D) + N(B + X), D = diag(d), N = squared Frobenius or Frobenius norm
    (offset_c/offset_a add the constant parts of the full Rc, Ra norms).
    """
    def __init__(self, A: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], B: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], d: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], norm: str = 'squared-frobenius', offset_c: typing.SupportsFloat | typing.SupportsIndex = 0.0, offset_a: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def cost_matrices(self, X: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]]:
        """
        (Rc^(n), Ra^(n)) = (A + D X^-1 D, B + X)
        """
    def gradient(self, X: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        grad_X E = Ga - X^-1 D Gc D X^-1
        """
    def gradient_L(self, L: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        grad_L E = 2 tril(grad_X E L)
        """
    def gradient_vs(self, v: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], s: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]]:
        """
        (dE/dv, dE/ds) of the paper's parametrisation (v free)
        """
    def objective(self, X: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> float:
        """
        E(X); +inf where X is not positive definite
        """
    def objective_L(self, L: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> float:
        """
        E(L L^T) for lower-triangular L
        """
    def objective_vs(self, v: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], s: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> float:
        """
        E(v, s) = N(A + D v s^-2 v^T D) + N(B + v s^2 v^T)
        """
    def stationarity(self, X: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]]:
        """
        (X Ga X, D Gc D): equal at a stationary point
        """
    @property
    def A(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def B(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def d(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def n(self) -> int:
        ...
    @property
    def norm(self) -> str:
        ...
class _LatentGoalAnalysis:
    """
    C++ core of lga_cpp.LatentGoalAnalysis (use that class)
    """
    def __init__(self, n_components: typing.SupportsInt | typing.SupportsIndex = 1, norm: str = 'squared-frobenius', scope: str = 'projected', solver: str = 'lbfgs', n_restarts: typing.SupportsInt | typing.SupportsIndex = 4, seed: typing.SupportsInt | typing.SupportsIndex = 0, max_iter: typing.SupportsInt | typing.SupportsIndex = -1, tol: typing.SupportsFloat | typing.SupportsIndex = -1.0, paper_step: typing.SupportsFloat | typing.SupportsIndex = 0.001, n_check_samples: typing.SupportsInt | typing.SupportsIndex = 8) -> None:
        ...
    def action_cost(self, psi_a: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def context_cost(self, psi_c: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def context_cost_sparse(self, psi_c: scipy.sparse.csr_matrix) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def fit(self, K: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], n_context_features: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def goals(self, psi_c: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    def goals_sparse(self, psi_c: scipy.sparse.csr_matrix) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    def outcomes(self, psi_a: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    def policy_scores(self, psi_c: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], psi_a: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], with_action_cost: bool = True) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    def policy_scores_sparse(self, psi_c: scipy.sparse.csr_matrix, psi_a: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], with_action_cost: bool = True) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    def reward(self, psi_c: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], psi_a: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def reward_sparse(self, psi_c: scipy.sparse.csr_matrix, psi_a: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def set_latent_basis(self, v: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], s: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        ...
    def truncated_reward(self, psi_c: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], psi_a: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def H(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def K(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def Kaa(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def Kca(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def Kcc(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def M(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def Ra(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def Rc(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def U(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def V(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def X(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def fitted(self) -> bool:
        ...
    @property
    def n_action_features(self) -> int:
        ...
    @property
    def n_components(self) -> int:
        ...
    @property
    def n_context_features(self) -> int:
        ...
    @property
    def problem_A(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def problem_B(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def rank(self) -> int:
        ...
    @property
    def s(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def self_check(self) -> dict:
        ...
    @property
    def singular_values(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def solution(self) -> dict:
        ...
    @property
    def v(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
class LocalLinearMap:
    """
    Local linear map y(x) = sum_k phi_k (o_k + M_k (x - c_k)), phi = softmax(-||x - c_k||^2 / r^2).
    
    Models within cutoff * radius of x contribute (found with a spatial grid). ``update(x, u, eta)``
    first inserts a model at x if no centre lies within ``radius`` (value and slope preserving), then
    applies o_k += eta phi_k u, M_k += eta phi_k u (x - c_k)^T. An empty map is the constant
    ``init_value``; the first inserted model gets N(0, init_sd^2) random parameters around it.
    """
    __hash__: typing.ClassVar[None] = None
    @staticmethod
    def from_bytes(data: bytes) -> LocalLinearMap:
        ...
    def __copy__(self) -> LocalLinearMap:
        ...
    def __deepcopy__(self, arg0: dict) -> LocalLinearMap:
        ...
    def __eq__(self, arg0: LocalLinearMap) -> bool:
        ...
    def __getstate__(self) -> bytes:
        ...
    def __init__(self, input_dim: typing.SupportsInt | typing.SupportsIndex, output_dim: typing.SupportsInt | typing.SupportsIndex, radius: typing.SupportsFloat | typing.SupportsIndex, cutoff: typing.SupportsFloat | typing.SupportsIndex = 3.0, init_value: typing.Any = None, init_sd: typing.SupportsFloat | typing.SupportsIndex = 0.0, seed: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
        ...
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: bytes) -> None:
        ...
    def add_model(self, centre: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offset: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], matrix: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        ...
    def ensure_model(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> bool:
        """
        insertion rule; True if a model was added
        """
    def jacobian(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        dy/dx, shape (output_dim, input_dim)
        """
    def nearest_distance(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> float:
        ...
    def neighbours(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> list[int]:
        """
        indices of the contributing models
        """
    def parameter_gradient(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (dy/dtheta)^T u at x
        """
    def parameters(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        flat theta: per model o_k then M_k row-major
        """
    def predict(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
        """
        y(x) for one input (1-D) or one per row (2-D)
        """
    def predict_exact(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        y(x) summed over all models (no cutoff)
        """
    def set_parameters(self, theta: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        ...
    def to_bytes(self) -> bytes:
        ...
    def train(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], target: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], eta: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        update(x, target - y(x), eta)
        """
    def update(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], eta: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        insertion, then o_k += eta phi_k u, M_k += eta phi_k u (x-c_k)^T
        """
    def weights(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        phi_k(x) for all models (0 beyond the cutoff)
        """
    @property
    def centres(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        c_k, one row per model
        """
    @property
    def cutoff(self) -> float:
        ...
    @property
    def init_sd(self) -> float:
        ...
    @property
    def init_value(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def input_dim(self) -> int:
        ...
    @property
    def matrices(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        M_k, shape (n_models, output_dim, input_dim)
        """
    @property
    def n_cells(self) -> int:
        """
        occupied cells of the neighbour grid
        """
    @property
    def n_models(self) -> int:
        """
        number of local models
        """
    @property
    def n_parameters(self) -> int:
        ...
    @property
    def neighbour_search(self) -> str:
        """
        'auto' (default), 'brute', 'occupied_cells' or 'neighbour_cells': same result, different cost
        """
    @neighbour_search.setter
    def neighbour_search(self, arg1: str) -> None:
        ...
    @property
    def offsets(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        o_k, one row per model
        """
    @property
    def output_dim(self) -> int:
        ...
    @property
    def radius(self) -> float:
        ...
class ObjectMotion:
    """
    Continuous object path: straight segments at constant speed between random targets
    uniform by area in the annulus sector r_min <= |o| <= r_max, angle_min..angle_max.
    """
    __hash__: typing.ClassVar[None] = None
    def __eq__(self, arg0: ObjectMotion) -> bool:
        ...
    def __init__(self, r_min: typing.SupportsFloat | typing.SupportsIndex = 0.4, r_max: typing.SupportsFloat | typing.SupportsIndex = 0.9, angle_min: typing.SupportsFloat | typing.SupportsIndex = 0.0, angle_max: typing.SupportsFloat | typing.SupportsIndex = 3.141592653589793, speed: typing.SupportsFloat | typing.SupportsIndex = 0.02, seed: typing.SupportsInt | typing.SupportsIndex = 0, angle_exponent: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def contains(self, p: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> bool:
        ...
    def load(self, data: bytes) -> None:
        ...
    def path(self, n: typing.SupportsInt | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        Advance n steps; returns the n positions (n x 2).
        """
    def save(self) -> bytes:
        ...
    def step(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        Advance one step; returns o_t.
        """
    @property
    def angle_exponent(self) -> float:
        ...
    @property
    def angle_max(self) -> float:
        ...
    @property
    def angle_min(self) -> float:
        ...
    @property
    def position(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        o_t, the current position
        """
    @property
    def r_max(self) -> float:
        ...
    @property
    def r_min(self) -> float:
        ...
    @property
    def speed(self) -> float:
        ...
    @property
    def steps(self) -> int:
        ...
    @property
    def target(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        ...
    @property
    def targets_drawn(self) -> int:
        ...
class OnlineLGA:
    """
    Online LGA: r^(c, a) = -||h^(c) - f^(a)||^2 + e^_c(c) + e^_a(a) + k, learned sample by sample.
    
    h^ (goal detection, context -> latent), f^ (self detection, action -> latent), e^_c, e^_a are
    local linear maps (radii 2.0, 0.25, 0.5, 0.5); ``update(c, a, r)`` applies the paper's rules
    (eta_d = 0.015, eta_c = 0.005, epsilon = 0.05) and returns the error e = r - r^(c, a).
    The defaults are the reaching experiment's (context_dim 6, action_dim 3, latent_dim 2).
    """
    __hash__: typing.ClassVar[None] = None
    @staticmethod
    def from_bytes(data: bytes) -> OnlineLGA:
        ...
    def __copy__(self) -> OnlineLGA:
        ...
    def __deepcopy__(self, arg0: dict) -> OnlineLGA:
        ...
    def __eq__(self, arg0: OnlineLGA) -> bool:
        ...
    def __getstate__(self) -> bytes:
        ...
    def __init__(self, *, context_dim: typing.SupportsInt | typing.SupportsIndex = 6, action_dim: typing.SupportsInt | typing.SupportsIndex = 3, latent_dim: typing.SupportsInt | typing.SupportsIndex = 2, radius_h: typing.SupportsFloat | typing.SupportsIndex = 2.0, radius_f: typing.SupportsFloat | typing.SupportsIndex = 0.25, radius_ec: typing.SupportsFloat | typing.SupportsIndex = 0.5, radius_ea: typing.SupportsFloat | typing.SupportsIndex = 0.5, eta_d: typing.SupportsFloat | typing.SupportsIndex = 0.015, eta_c: typing.SupportsFloat | typing.SupportsIndex = 0.005, epsilon: typing.SupportsFloat | typing.SupportsIndex = 0.05, init_sd: typing.SupportsFloat | typing.SupportsIndex = 0.01, cutoff: typing.SupportsFloat | typing.SupportsIndex = 3.0, seed: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: bytes) -> None:
        ...
    def effort_action(self, a: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> float:
        """
        e^_a(a)
        """
    def effort_context(self, c: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> float:
        """
        e^_c(c)
        """
    def goal(self, c: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        latent goal x^* = h^(c)
        """
    def goals(self, C: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        h^ of every row of C
        """
    def outcome(self, a: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        latent outcome x^ = f^(a)
        """
    def outcomes(self, A: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        f^ of every row of A
        """
    def partial_fit(self, C: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], A: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], r: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> OnlineLGA:
        """
        scikit-learn style: update_many, returns self
        """
    def predict(self, c: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], a: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
        """
        r^(c, a) for one sample (1-D) or one per row (2-D)
        """
    def replay(self, C: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], A: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], r: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], passes: typing.SupportsInt | typing.SupportsIndex = 10, seed: typing.SupportsInt | typing.SupportsIndex = 0) -> float:
        """
        Consolidation: ``passes`` passes over the rows of (C, A, r), each in a fresh random order
        (seeded by ``seed``), every row through ``update``. Each row's neighbour sets are computed on its
        first visit and reused on the others (bit for bit what the same updates give one by one). Returns the
        mean squared error of the ``len(r) * passes`` updates.
        """
    def set_neighbour_search(self, mode: str) -> None:
        """
        neighbour search of all four maps (same results; for benchmarks)
        """
    def to_bytes(self) -> bytes:
        ...
    def update(self, c: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], a: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], r: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        one online step; returns e = r - r^(c, a) before it
        """
    def update_many(self, C: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], A: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], r: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        update with every row in order; returns the errors
        """
    @property
    def action_dim(self) -> int:
        ...
    @property
    def bias(self) -> float:
        """
        k
        """
    @property
    def context_dim(self) -> int:
        ...
    @property
    def ea(self) -> LocalLinearMap:
        """
        copy of e^_a
        """
    @property
    def ec(self) -> LocalLinearMap:
        """
        copy of e^_c
        """
    @property
    def f(self) -> LocalLinearMap:
        """
        copy of f^
        """
    @property
    def h(self) -> LocalLinearMap:
        """
        copy of h^ (LocalLinearMap)
        """
    @property
    def latent_dim(self) -> int:
        ...
    @property
    def model_counts(self) -> dict:
        """
        number of local models of h^, f^, e^_c, e^_a
        """
    @property
    def n_updates(self) -> int:
        ...
    @property
    def params(self) -> dict:
        ...
class PlanarArm:
    """
    The planar 3-joint arm of the reaching experiment (paper Sec. V).
    
    Shoulder at the origin, y up; segment k has the absolute angle θ_k = q1 + … + qk and length l_k
    (default 1/3 each: the hand reaches radii 1/3 … 1). Joint limits q1 ∈ [−π, π], q2, q3 ∈ [−π/2, π/2].
    Posture arguments are (3,) arrays or (N, 3) batches; object positions (2,) or (N, 2), broadcast.
    """
    def __getstate__(self) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
        ...
    def __init__(self, lengths: typing.Any = 0.3333333333333333, lower: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = [-3.141592653589793, -1.5707963267948966, -1.5707963267948966], upper: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = [3.141592653589793, 1.5707963267948966, 1.5707963267948966]) -> None:
        """
        lengths: a number (all three segments) or 3 numbers, each finite and > 0; lower/upper: joint limits.
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def arm_contact(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], o: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], object_radius: typing.SupportsFloat | typing.SupportsIndex = 0.1, margin: typing.SupportsFloat | typing.SupportsIndex = 0.020833333333333332, hand_radius: typing.SupportsFloat | typing.SupportsIndex = 0.10416666666666667) -> typing.Any:
        """
        Some segment within object_radius + margin of o (defaults 0.1 + 1/48), or hand contact.
        """
    def clip(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
        """
        q clipped to the joint limits entry by entry (the executed action).
        """
    def hand(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
        """
        Hand position x = Σ_k l_k (cos θ_k, sin θ_k): (2,) or (N, 2).
        """
    def hand_contact(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], o: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], object_radius: typing.SupportsFloat | typing.SupportsIndex = 0.1, hand_radius: typing.SupportsFloat | typing.SupportsIndex = 0.10416666666666667) -> typing.Any:
        """
        ‖hand − o‖ ≤ object_radius + hand_radius (defaults 0.1 and 2.5/24): bool or (N,) bool.
        """
    def jacobian(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.float64]:
        """
        ∂hand/∂q (2, 3) at one posture.
        """
    def joints(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
        """
        Shoulder, elbow, wrist and hand positions as rows: (4, 2) or (N, 4, 2).
        """
    def sample_postures(self, n: typing.SupportsInt | typing.SupportsIndex, seed: typing.SupportsInt | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
        """
        n postures uniform within the joint limits (seeded std::mt19937_64).
        """
    def segment_distances(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], o: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
        """
        Distances from o to the three segments: (3,) or (N, 3).
        """
    def within_limits(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
        ...
    @property
    def lengths(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def lower(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def reach(self) -> float:
        """
        l1 + l2 + l3, the largest hand radius.
        """
    @property
    def upper(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
class R6BReader:
    """
    Streaming reader of Yahoo! R6B click logs (plain or gzip); see lga_cpp.recommend.r6b.R6BReader.
    """
    def __init__(self, paths: collections.abc.Sequence[str], batch_size: typing.SupportsInt | typing.SupportsIndex = 100000, skip_malformed: bool = False, max_reported: typing.SupportsInt | typing.SupportsIndex = 10, articles: collections.abc.Sequence[str] = [], extend_articles: bool = False, buffer_bytes: typing.SupportsInt | typing.SupportsIndex = 4194304, max_line_bytes: typing.SupportsInt | typing.SupportsIndex = 1048576) -> None:
        ...
    def article_index(self, token: str) -> int:
        ...
    def article_names(self) -> list[str]:
        ...
    def article_numbers(self) -> list[int]:
        ...
    def next_batch(self) -> typing.Any:
        """
        The next batch as a dict of arrays (timestamps, displayed, clicks, feature_indptr, feature_indices, pool_indptr, pool_indices, line_numbers, file_indices), or None at the end.
        """
    @property
    def bytes_read(self) -> int:
        ...
    @property
    def current_file(self) -> int:
        ...
    @property
    def events_read(self) -> int:
        ...
    @property
    def lines_read(self) -> int:
        ...
    @property
    def malformed_count(self) -> int:
        ...
    @property
    def malformed_lines(self) -> list:
        ...
    @property
    def n_articles(self) -> int:
        ...
    @property
    def paths(self) -> list[str]:
        ...
    @property
    def total_bytes(self) -> int:
        ...
class R6BWriter:
    """
    Writer of the R6B click-log format (plain or gzip).
    """
    def __init__(self, path: str, article_names: collections.abc.Sequence[str], gzip_level: typing.SupportsInt | typing.SupportsIndex = 0, append: bool = False) -> None:
        ...
    def close(self) -> None:
        ...
    def write(self, timestamps: typing.Annotated[numpy.typing.ArrayLike, numpy.int64], displayed: typing.Annotated[numpy.typing.ArrayLike, numpy.int64], clicks: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], feature_indptr: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], feature_indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], pool_indptr: typing.Annotated[numpy.typing.ArrayLike, numpy.int64], pool_indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32]) -> None:
        ...
    @property
    def events_written(self) -> int:
        ...
class ReachingParams:
    """
    Every parameter of the reaching experiment; defaults = the paper's values or docs/design/reaching.md's.
    """
    field_names: typing.ClassVar[list] = ['object_r_min', 'object_r_max', 'object_angle_min', 'object_angle_max', 'object_speed', 'noise_dims', 'noise_std', 'reward_normaliser', 'saliency_sigma', 'latent_dim', 'eta_d', 'eta_c', 'epsilon', 'radius_h', 'radius_f', 'radius_ec', 'radius_ea', 'init_sd', 'cutoff', 'gb_eta', 'gb_radius', 'gb_sigma', 'gb_sigma_delta_ratio', 'home_q1', 'home_q2', 'home_q3', 'home_probability', 'home_interval', 'epoch_samples', 'consolidation', 'replay_size', 'replay_passes', 'gb_replay_passes', 'distal_limit', 'object_angle_exponent', 'hand_intensity']
    def __init__(self) -> None:
        ...
    def validate(self) -> None:
        """
        Raise ValueError naming the first bad field.
        """
    @property
    def consolidation(self) -> bool:
        """
        replay the buffer after every epoch
        """
    @consolidation.setter
    def consolidation(self, arg0: bool) -> None:
        ...
    @property
    def cutoff(self) -> float:
        """
        LLM neighbour cutoff (units of radius)
        """
    @cutoff.setter
    def cutoff(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def distal_limit(self) -> float:
        """
        joint limits of q2, q3: [-distal_limit, distal_limit] [rad]
        """
    @distal_limit.setter
    def distal_limit(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def epoch_samples(self) -> int:
        """
        samples per epoch
        """
    @epoch_samples.setter
    def epoch_samples(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def epsilon(self) -> float:
        """
        ε
        """
    @epsilon.setter
    def epsilon(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def eta_c(self) -> float:
        """
        η_c
        """
    @eta_c.setter
    def eta_c(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def eta_d(self) -> float:
        """
        η_d
        """
    @eta_d.setter
    def eta_d(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gb_eta(self) -> float:
        """
        η of goal babbling
        """
    @gb_eta.setter
    def gb_eta(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gb_radius(self) -> float:
        """
        LLM radius of g, the paper's 0.15 latent (GoalBabbling's: 0.06, docs/design/reaching.md §14)
        """
    @gb_radius.setter
    def gb_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gb_replay_passes(self) -> int:
        """
        replay passes of goal babbling per consolidation (0 = off, the paper's); independent of replay_passes
        """
    @gb_replay_passes.setter
    def gb_replay_passes(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def gb_sigma(self) -> float:
        """
        exploration amplitude σ
        """
    @gb_sigma.setter
    def gb_sigma(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gb_sigma_delta_ratio(self) -> float:
        """
        σ_Δ / σ (GoalBabbling's: 0.1)
        """
    @gb_sigma_delta_ratio.setter
    def gb_sigma_delta_ratio(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def hand_intensity(self) -> float:
        """
        intensity of the hand disk in the camera image (segments: 0.5)
        """
    @hand_intensity.setter
    def hand_intensity(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def home_interval(self) -> int:
        """
        steps between home returns
        """
    @home_interval.setter
    def home_interval(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def home_probability(self) -> float:
        """
        probability of a home return (off by default; 0.1 as an option, docs/design/reaching.md §6)
        """
    @home_probability.setter
    def home_probability(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def home_q1(self) -> float:
        """
        a_home, joint 1 [rad] (its hand at the region's middle)
        """
    @home_q1.setter
    def home_q1(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def home_q2(self) -> float:
        """
        a_home, joint 2 [rad]
        """
    @home_q2.setter
    def home_q2(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def home_q3(self) -> float:
        """
        a_home, joint 3 [rad]
        """
    @home_q3.setter
    def home_q3(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def init_sd(self) -> float:
        """
        ĥ, f̂ initial parameters N(0, init_sd²)
        """
    @init_sd.setter
    def init_sd(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def latent_dim(self) -> int:
        """
        n, the dimension of the latent goal/outcome space
        """
    @latent_dim.setter
    def latent_dim(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def noise_dims(self) -> int:
        """
        number of noise dimensions: ε ∈ R^noise_dims in the context
        """
    @noise_dims.setter
    def noise_dims(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def noise_std(self) -> float:
        """
        ε_i ~ N(0, noise_std²) (paper: "N(0.5, 0)", a typo)
        """
    @noise_std.setter
    def noise_std(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def object_angle_exponent(self) -> float:
        """
        γ of the object's target angle (1 = uniform; < 1 visits the ends of the angle range more often)
        """
    @object_angle_exponent.setter
    def object_angle_exponent(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def object_angle_max(self) -> float:
        """
        angle range of the object region [rad]: end
        """
    @object_angle_max.setter
    def object_angle_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def object_angle_min(self) -> float:
        """
        angle range of the object region [rad]: start
        """
    @object_angle_min.setter
    def object_angle_min(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def object_r_max(self) -> float:
        """
        outer radius of the object region
        """
    @object_r_max.setter
    def object_r_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def object_r_min(self) -> float:
        """
        inner radius of the object region (0.4 <= |o| <= 0.9)
        """
    @object_r_min.setter
    def object_r_min(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def object_speed(self) -> float:
        """
        path length of the object per step
        """
    @object_speed.setter
    def object_speed(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def radius_ea(self) -> float:
        """
        LLM radius of ê_a
        """
    @radius_ea.setter
    def radius_ea(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def radius_ec(self) -> float:
        """
        LLM radius of ê_c
        """
    @radius_ec.setter
    def radius_ec(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def radius_f(self) -> float:
        """
        LLM radius of f̂
        """
    @radius_f.setter
    def radius_f(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def radius_h(self) -> float:
        """
        LLM radius of ĥ
        """
    @radius_h.setter
    def radius_h(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def replay_passes(self) -> int:
        """
        replay passes of the LGA update per consolidation
        """
    @replay_passes.setter
    def replay_passes(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def replay_size(self) -> int:
        """
        samples of the replay ring buffer
        """
    @replay_size.setter
    def replay_size(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def reward_normaliser(self) -> float:
        """
        C of r = max(Ŝ) / C
        """
    @reward_normaliser.setter
    def reward_normaliser(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def saliency_sigma(self) -> float:
        """
        blur of the visual field [px]
        """
    @saliency_sigma.setter
    def saliency_sigma(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class ReachingExperiment:
    """
    The closed loop of the reaching experiment (paper Sec. V), one epoch per call.
    """
    __hash__: typing.ClassVar[None] = None
    @staticmethod
    def from_bytes(data: bytes) -> ReachingExperiment:
        ...
    def __eq__(self, arg0: ReachingExperiment) -> bool:
        ...
    def __getstate__(self) -> bytes:
        ...
    def __init__(self, params: ReachingParams = ..., seed: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: bytes) -> None:
        ...
    def context_for(self, o: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], noise: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def goal(self, c: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        x̂* = ĥ(c)
        """
    def inverse(self, goal: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        clip(g(goal)), the noise-free inverse model
        """
    def joints(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        Shoulder, elbow, wrist, hand positions (4 x 2) of posture q.
        """
    def load(self, data: bytes) -> None:
        """
        Restore a state saved by an experiment with the same params and seed.
        """
    def model_counts(self) -> dict:
        ...
    def outcome(self, a: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        x̂ = f̂(a)
        """
    def run_epoch(self) -> dict:
        """
        Run epoch_samples samples and the consolidation; returns the epoch's arrays (dict).
        """
    def save(self) -> bytes:
        """
        The complete state as bytes.
        """
    def scene(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], o: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> dict:
        """
        Render posture q with the object at o: image, saliency maps, reward.
        """
    @property
    def babbling(self) -> GoalBabbling:
        """
        copy of the goal-babbling inverse model (lga_cpp.GoalBabbling)
        """
    @property
    def epochs(self) -> int:
        ...
    @property
    def joint_limits(self) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]]:
        """
        (lower, upper) joint limits of the arm: q1 in [-pi, pi], q2, q3 in [-distal_limit, distal_limit]
        """
    @property
    def lga(self) -> OnlineLGA:
        """
        copy of the online LGA learner (lga_cpp.OnlineLGA)
        """
    @property
    def object_position(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        ...
    @property
    def params(self) -> ReachingParams:
        ...
    @property
    def previous_hand(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        ...
    @property
    def replay_stored(self) -> int:
        ...
    @property
    def samples(self) -> int:
        ...
    @property
    def seed(self) -> int:
        ...
class VisitPlan:
    """
    The preparation shared by batched evaluations of policies on the same visits:
    the contexts (CSR: context_indptr (N+1,), context_indices, context_data of the same length or empty
    for binary contexts) and pools (CSR of article indices) validated for n_features context columns and
    n_articles articles, the distinct pools, the visits sorted by (context, pool) with the reuse of
    repeated visits and the shared prefixes of consecutive contexts, the shards of n_threads threads
    (≤ 0: OpenMP default). ``recommend_linear(W_stacked, biases)`` and ``recommend_low_rank(U, V,
    biases, ranks)`` score policies on it (equal to recommend_linear_many / recommend_low_rank_many on
    the same inputs). ValueError / IndexError as recommend_linear.
    """
    def __init__(self, context_indptr: numpy.ndarray[typing.Any, numpy.dtype[typing.Any]], context_indices: numpy.ndarray[typing.Any, numpy.dtype[typing.Any]], context_data: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], pool_indptr: numpy.ndarray[typing.Any, numpy.dtype[typing.Any]], pool_indices: numpy.ndarray[typing.Any, numpy.dtype[typing.Any]], n_features: typing.SupportsInt | typing.SupportsIndex, n_articles: typing.SupportsInt | typing.SupportsIndex, n_threads: typing.SupportsInt | typing.SupportsIndex = 0, deduplicate: bool = True) -> None:
        ...
    def recommend_linear(self, W_stacked: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], biases: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.int32]:
        """
        recommend_linear_many on the plan's visits: W_stacked (P·n_features, n_articles), biases (P, n_articles); int32 (N, P).
        """
    def recommend_linear_into(self, W_stacked: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], biases: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], out: numpy.ndarray[typing.Any, numpy.dtype[typing.Any]], columns: typing.Annotated[numpy.typing.ArrayLike, numpy.int64]) -> None:
        """
        recommend_linear, written into out[:, columns] (out: a writable C-contiguous int32 (N, Q) array; columns: P distinct column indices); the other columns are not touched.
        """
    def recommend_low_rank(self, U: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], V: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], biases: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], ranks: typing.Annotated[numpy.typing.ArrayLike, numpy.int64]) -> numpy.typing.NDArray[numpy.int32]:
        """
        recommend_low_rank_many on the plan's visits: U (n_features, R), V (R, n_articles), biases (J, n_articles), ranks (J,) in [0, R]; int32 (N, J).
        """
    def recommend_low_rank_into(self, U: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], V: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], biases: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], ranks: typing.Annotated[numpy.typing.ArrayLike, numpy.int64], out: numpy.ndarray[typing.Any, numpy.dtype[typing.Any]], columns: typing.Annotated[numpy.typing.ArrayLike, numpy.int64]) -> None:
        """
        recommend_low_rank, written into out[:, columns] (as recommend_linear_into).
        """
    @property
    def n_articles(self) -> int:
        ...
    @property
    def n_features(self) -> int:
        ...
    @property
    def n_pool_entries(self) -> int:
        """
        the total length of the distinct pools
        """
    @property
    def n_pools(self) -> int:
        """
        the distinct pools (rows equal entry by entry)
        """
    @property
    def n_visits(self) -> int:
        ...
class QuadraticRewardModel:
    """
    Quadratic reward model r = φᵀKφ = ψcᵀKccψc + 2ψcᵀKcaψa + ψaᵀKaaψa (paper Sec. III), fitted from
    RewardStatistics(design='quadratic'). solver 'exact' (minimum-norm least squares) or 'paper' (batch
    gradient descent: epochs × step from 0, then whitened contexts, whitened_epochs × whitened_step).
    gauge 'minimum-norm' or 'ranking' (same predictions, Kca centred over actions; docs/design/lga_batch.md §4).
    """
    @staticmethod
    def apply_ranking_gauge(K: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], n_context_features: typing.SupportsInt | typing.SupportsIndex, constant_feature: typing.SupportsInt | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @staticmethod
    def from_matrix(K: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], n_context_features: typing.SupportsInt | typing.SupportsIndex, one_hot_actions: bool = True, solver: str = 'given', gauge: str = 'given') -> QuadraticRewardModel:
        ...
    def __init__(self) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def fit(self, statistics: ..., *, solver: str = 'exact', ridge: typing.SupportsFloat | typing.SupportsIndex = 0.0, gauge: str = 'minimum-norm', constant_feature: typing.Any = None, step: typing.SupportsFloat | typing.SupportsIndex = 0.01, epochs: typing.SupportsInt | typing.SupportsIndex = 10000, whitened_step: typing.SupportsFloat | typing.SupportsIndex = 0.0001, whitened_epochs: typing.SupportsInt | typing.SupportsIndex = 1000) -> QuadraticRewardModel:
        ...
    def predict(self, contexts: typing.Any, actions: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        predicted rewards (N)
        """
    def scores(self, contexts: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        policy scores (N×m) for one-hot actions
        """
    def theta(self, layout: ...) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        θ in the layout of the given quadratic statistics
        """
    @property
    def K(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def Kaa(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def Kca(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def Kcc(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def constant_feature(self) -> typing.Any:
        ...
    @property
    def fitted(self) -> bool:
        ...
    @property
    def gauge(self) -> str:
        ...
    @property
    def loss_history(self) -> list[float]:
        ...
    @property
    def n_action_features(self) -> int:
        ...
    @property
    def n_active_parameters(self) -> int:
        ...
    @property
    def n_context_features(self) -> int:
        ...
    @property
    def one_hot_actions(self) -> bool:
        ...
    @property
    def ridge_lambda(self) -> float:
        ...
    @property
    def solver(self) -> str:
        ...
    @property
    def train_rmse(self) -> float:
        ...
    @property
    def whitening(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
class BilinearRewardModel:
    """
    Bilinear reward model r = ψcᵀBψa (baseline, docs/design/lga_batch.md §5), fitted from RewardStatistics(design='bilinear').
    Only the 'minimum-norm' gauge.
    """
    @staticmethod
    def from_matrix(B: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], one_hot_actions: bool = True, solver: str = 'given') -> BilinearRewardModel:
        ...
    def __init__(self) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def fit(self, statistics: ..., *, solver: str = 'exact', ridge: typing.SupportsFloat | typing.SupportsIndex = 0.0, gauge: str = 'minimum-norm', constant_feature: typing.Any = None, step: typing.SupportsFloat | typing.SupportsIndex = 0.01, epochs: typing.SupportsInt | typing.SupportsIndex = 10000, whitened_step: typing.SupportsFloat | typing.SupportsIndex = 0.0001, whitened_epochs: typing.SupportsInt | typing.SupportsIndex = 1000) -> BilinearRewardModel:
        ...
    def predict(self, contexts: typing.Any, actions: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        predicted rewards (N)
        """
    def scores(self, contexts: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        policy scores (N×m) for one-hot actions
        """
    def theta(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def B(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def constant_feature(self) -> typing.Any:
        ...
    @property
    def fitted(self) -> bool:
        ...
    @property
    def loss_history(self) -> list[float]:
        ...
    @property
    def n_action_features(self) -> int:
        ...
    @property
    def n_active_parameters(self) -> int:
        ...
    @property
    def n_context_features(self) -> int:
        ...
    @property
    def one_hot_actions(self) -> bool:
        ...
    @property
    def ridge_lambda(self) -> float:
        ...
    @property
    def solver(self) -> str:
        ...
    @property
    def train_rmse(self) -> float:
        ...
    @property
    def whitening(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
class RewardStatistics:
    """
    Sufficient statistics of a reward regression (docs/design/lga_batch.md §4): G = ZᵀZ, b = Zᵀr, Σr², N.
    
    design "quadratic": r = φᵀKφ, θ = upper triangle of K (z_ij = φiφj, ×2 off the diagonal; with one-hot
    actions only the Kaa diagonal). design "bilinear": r = ψcᵀBψa, θ = vec(B). Accumulate batches with
    accumulate(), combine shards with merge() (exactly the statistics of the concatenated data), serialise
    with to_bytes()/from_bytes() or pickle.
    """
    @staticmethod
    def from_bytes(data: bytes) -> RewardStatistics:
        ...
    def __copy__(self) -> RewardStatistics:
        ...
    def __deepcopy__(self, memo: dict) -> RewardStatistics:
        ...
    def __getstate__(self) -> tuple[bytes]:
        ...
    def __init__(self, design: str, n_context_features: typing.SupportsInt | typing.SupportsIndex, n_action_features: typing.SupportsInt | typing.SupportsIndex, one_hot_actions: bool = True) -> None:
        """
        design: 'quadratic' or 'bilinear'; n_action_features = number of actions when one_hot_actions.
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def aa_index(self, k: typing.SupportsInt | typing.SupportsIndex, l: typing.SupportsInt | typing.SupportsIndex) -> int:
        ...
    def accumulate(self, contexts: typing.Any, actions: typing.Any, rewards: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], n_threads: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
        """
        Adds a batch: contexts (N×p' float array or CSR matrix), actions (N integer indices or N×m' floats), rewards (N). Binary contexts with one-hot actions take the fast subset-count path.
        """
    def bilinear_part(self) -> RewardStatistics:
        """
        The bilinear design's statistics on the same events, read off these quadratic one-hot statistics
        (G_B = G[ca, ca]/4, b_B = b[ca]/2: bit-identical to accumulating them on binary contexts).
        """
    def ca_index(self, i: typing.SupportsInt | typing.SupportsIndex, k: typing.SupportsInt | typing.SupportsIndex) -> int:
        ...
    def cc_index(self, i: typing.SupportsInt | typing.SupportsIndex, j: typing.SupportsInt | typing.SupportsIndex) -> int:
        ...
    def loss(self, theta: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> float:
        """
        (1/2N)‖Zθ − r‖² from the statistics
        """
    def merge(self, other: RewardStatistics) -> RewardStatistics:
        """
        self += other (same design and dimensions); returns self.
        """
    def settle(self) -> None:
        """
        Adds the pending subset counts of binary batches into G, b and the context moments (every reader
        of the statistics does it first; accumulating batch by batch defers it to one assembly).
        """
    def to_bytes(self) -> bytes:
        ...
    @property
    def constant_feature(self) -> typing.Any:
        """
        index of a context feature equal to 1 in every event, or None
        """
    @property
    def context_gram(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
    @property
    def context_sum(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
    @property
    def design(self) -> str:
        ...
    @property
    def gram(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        G = ZᵀZ (q×q, read-only view)
        """
    @property
    def moment(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        b = Zᵀr (read-only view)
        """
    @property
    def n_action_features(self) -> int:
        ...
    @property
    def n_actions(self) -> typing.Any:
        """
        number of actions (one-hot) or None
        """
    @property
    def n_context_features(self) -> int:
        ...
    @property
    def n_events(self) -> int:
        ...
    @property
    def n_parameters(self) -> int:
        ...
    @property
    def one_hot_actions(self) -> bool:
        ...
    @property
    def sum_rewards(self) -> float:
        ...
    @property
    def sum_squared_rewards(self) -> float:
        ...
class SaliencyReward:
    """
    The visual-saliency reward of the reaching experiment.
    
    L0 = image, L(k+1) = pyrDown(Lk) (48, 24, 12, 6, 3); Uk = pyrUp^k(Lk); S = Σ_{i<j} |Ui − Uj|;
    Ŝ = GaussianBlur(S, σ = 10, BORDER_CONSTANT); r = max Ŝ / C. `renderer` defaults to SceneRenderer().
    The constructor calls cv::setNumThreads(1) when single_threaded (a process-wide OpenCV setting).
    """
    def __getstate__(self) -> tuple[typing.Any, int, float, bool, float, bool]:
        ...
    def __init__(self, renderer: ... = None, levels: typing.SupportsInt | typing.SupportsIndex = 5, sigma: typing.SupportsFloat | typing.SupportsIndex = 10.0, constant_border: bool = True, normaliser: typing.SupportsFloat | typing.SupportsIndex = 0.644, single_threaded: bool = True) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def maps(self) -> dict:
        """
        Intermediate maps of the last score()/reward() call (copies): image, levels Lk, upsampled Uk, saliency S, smoothed Ŝ, argmax (col, row), max_saliency, reward.
        """
    def reward(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], o: typing.Any = None) -> float:
        """
        Render posture q with the object at o (None: absent) and score.
        """
    def rewards(self, Q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], O: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], n_threads: typing.SupportsInt | typing.SupportsIndex = 1) -> numpy.typing.NDArray[numpy.float64]:
        """
        Rewards of the postures Q (N, 3) with objects O (N, 2) or one object (2,)/(1, 2); GIL released.
        n_threads > 1 splits the rows over that many threads (each with its own buffers); same results.
        """
    def score(self, image: numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]) -> float:
        """
        r = max Ŝ / C of a (size, size) float32/float64 image.
        """
    @property
    def argmax(self) -> tuple[int, int]:
        """
        (col, row) of the maximum of Ŝ in the last call.
        """
    @property
    def constant_border(self) -> bool:
        ...
    @property
    def levels(self) -> int:
        ...
    @property
    def max_saliency(self) -> float:
        """
        max Ŝ of the last call.
        """
    @property
    def normaliser(self) -> float:
        """
        C: reward = max Ŝ / C.
        """
    @property
    def renderer(self) -> ...:
        """
        A copy of the renderer.
        """
    @property
    def sigma(self) -> float:
        ...
    @property
    def size(self) -> int:
        ...
class SceneRenderer:
    """
    The 48×48 camera image of the reaching experiment.
    
    Pixel (col, row) = (24 + 24x, 24 − 24y). Arm layer: three 1-px anti-aliased segments at intensity
    arm_intensity (0.5) and a hand disk of radius 2.5 px at hand_intensity (None: arm_intensity),
    combined by max; object layer: a disk of radius 2.4 px at 1.0; image = arm layer + object layer
    (overlap reaches 1.5). render() returns a float32 copy.
    """
    def __getstate__(self) -> tuple[typing.Any, int, float, float, float, float, float, float]:
        ...
    def __init__(self, arm: PlanarArm = None, size: typing.SupportsInt | typing.SupportsIndex = 48, pixels_per_unit: typing.SupportsFloat | typing.SupportsIndex = 24.0, hand_radius_px: typing.SupportsFloat | typing.SupportsIndex = 2.5, object_radius_px: typing.SupportsFloat | typing.SupportsIndex = 2.4, arm_intensity: typing.SupportsFloat | typing.SupportsIndex = 0.5, object_intensity: typing.SupportsFloat | typing.SupportsIndex = 1.0, hand_intensity: typing.SupportsFloat | typing.SupportsIndex | None = None) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def render(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], o: typing.Any = None) -> numpy.typing.NDArray[numpy.float32]:
        """
        Image (size, size) float32 of posture q and the object at o (None: no object).
        """
    def to_pixel(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.float64]:
        """
        (col, row) = (c0 + s·x, c0 − s·y) of a world point.
        """
    @property
    def arm(self) -> PlanarArm:
        ...
    @property
    def arm_intensity(self) -> float:
        ...
    @property
    def arm_layer(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        Arm layer of the last render.
        """
    @property
    def hand_intensity(self) -> float:
        ...
    @property
    def hand_radius_px(self) -> float:
        ...
    @property
    def image(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        Image of the last render.
        """
    @property
    def object_intensity(self) -> float:
        ...
    @property
    def object_layer(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        Object layer of the last render.
        """
    @property
    def object_radius_px(self) -> float:
        ...
    @property
    def pixels_per_unit(self) -> float:
        ...
    @property
    def size(self) -> int:
        ...
def numerical_rank(A: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], rtol: typing.SupportsFloat | typing.SupportsIndex = 1e-10) -> int:
    """
    number of singular values of A above rtol·σ₁ (0 for a zero or empty A): the rank check of
    LatentGoalAnalysis on Kca (n_components may not exceed it)
    """
def recommend_from_scores(scores: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], pool_indptr: typing.Annotated[numpy.typing.ArrayLike, numpy.int64], pool_indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int64]) -> numpy.typing.NDArray[numpy.int64]:
    """
    Greedy policy π(c_t) = argmax over the pool A(t) of scores[t, a], for every visit t.
    
    scores: (N, m) float array; pool_indptr (N+1,) and pool_indices: the pools as CSR rows of article
    indices. Ties go to the lowest article index. Returns an int64 array of N article indices.
    Raises ValueError for an empty pool, a non-finite score in a pool or inconsistent shapes, and
    IndexError for an article index outside [0, m).
    """
def recommend_linear(context_indptr: typing.Annotated[numpy.typing.ArrayLike, numpy.int64], context_indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int64], context_data: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], W: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], bias: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], pool_indptr: typing.Annotated[numpy.typing.ArrayLike, numpy.int64], pool_indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int64]) -> numpy.typing.NDArray[numpy.int64]:
    """
    Greedy policy of an affine score, without an N×m score matrix:
    π(c_t) = argmax_{a ∈ A(t)} ψc(t)ᵀ W[:, a] + bias[a], ties to the lowest article index.
    
    Contexts ψc as CSR (context_indptr (N+1,), context_indices, context_data: same length as the
    indices or empty for binary ones); W (p, m); bias (m,); pools as CSR of article indices.
    Returns an int64 array of N article indices. ValueError for inconsistent shapes, an empty pool
    or non-finite inputs; IndexError for a feature or article index out of range.
    """
def recommend_linear_many(context_indptr: typing.Annotated[numpy.typing.ArrayLike, numpy.int64], context_indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int64], context_data: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], W_stacked: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], biases: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], pool_indptr: typing.Annotated[numpy.typing.ArrayLike, numpy.int64], pool_indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int64], n_threads: typing.SupportsInt | typing.SupportsIndex = 0, deduplicate: bool = True) -> numpy.typing.NDArray[numpy.int32]:
    """
    Greedy choices of P affine policies in one pass (exactly recommend_linear per policy):
    out[t, k] = argmax_{a ∈ A(t)} ψc(t)ᵀ W_k[:, a] + biases[k, a], ties to the lowest article index.
    
    W_stacked: (P·p, m), policy k's W in rows k·p … (k+1)·p − 1; biases: (P, m). Contexts and pools as
    for recommend_linear. The visits are sorted by (context, pool): equal (context, pool) visits share
    their choices and consecutive contexts share the sums of their common prefix (deduplicate=False:
    every visit computed on its own; the same result). n_threads ≤ 0: OpenMP default; the result does
    not depend on it. Returns an int32 array (N, P) of article indices.
    """
def recommend_low_rank_many(context_indptr: typing.Annotated[numpy.typing.ArrayLike, numpy.int64], context_indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int64], context_data: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], U: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], V: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], biases: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], ranks: typing.Annotated[numpy.typing.ArrayLike, numpy.int64], pool_indptr: typing.Annotated[numpy.typing.ArrayLike, numpy.int64], pool_indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int64], n_threads: typing.SupportsInt | typing.SupportsIndex = 0, deduplicate: bool = True) -> numpy.typing.NDArray[numpy.int32]:
    """
    Greedy choices of the truncations of one nested low-rank family in one pass:
    out[t, j] = argmax_{a ∈ A(t)} biases[j, a] + Σ_{k < ranks[j]} (U[:, k]ᵀψc(t)) V[k, a], ties to the
    lowest article index (W_j = U[:, :ranks[j]] V[:ranks[j]], up to rounding).
    
    U: (p, R); V: (R, m); biases: (J, m); ranks: (J,) in [0, R]. Contexts and pools as for
    recommend_linear_many (the same ordering and reuse of repeated visits). n_threads ≤ 0: OpenMP
    default; the result does not depend on it. Returns an int32 array (N, J) of article indices.
    ValueError for inconsistent shapes, non-finite inputs or a rank out of range; IndexError for a
    feature or article index out of range.
    """
def recommend_matches(scores: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], pool_indptr: typing.Annotated[numpy.typing.ArrayLike, numpy.int64], pool_indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int64], displayed: typing.Annotated[numpy.typing.ArrayLike, numpy.int64]) -> numpy.typing.NDArray[numpy.bool]:
    """
    Replay match mask: out[t] = (argmax over pool t of scores[t] == displayed[t]).
    
    Validates as recommend_from_scores and that each displayed article is in its visit's pool
    (ValueError naming the visit otherwise).
    """
def ridge_penalty(statistics: ..., constant_feature: typing.SupportsInt | typing.SupportsIndex = -1) -> numpy.typing.NDArray[numpy.float64]:
    """
    The ridge weights w (one per parameter, in the layout of the statistics) of solver='exact' and
    'paper': 0 for the per-article terms (Kaa[a,a], Kca[c0,a]; bilinear B[c0,a]) and the constant
    feature's terms (Kcc[c0,i]), 1 otherwise (docs/design/lga_batch.md §4). constant_feature -1: none.
    """
def solve_goal_space_lbfgs(problem: GoalSpaceProblem, gradient_tol: typing.SupportsFloat | typing.SupportsIndex = 1e-10, max_iter: typing.SupportsInt | typing.SupportsIndex = 1000, history: typing.SupportsInt | typing.SupportsIndex = 10, n_starts: typing.SupportsInt | typing.SupportsIndex = 1, seed: typing.SupportsInt | typing.SupportsIndex = 0) -> dict:
    """
    Default solver: normalise by c = max(d), L-BFGS over X = L L^T from X0 = D/c (+ n_starts-1 seeded random SPD starts), keep the best; returns a dict (X, v, s, objective, n_iter, best_start, ...)
    """
def solve_goal_space_paper(problem: GoalSpaceProblem, step: typing.SupportsFloat | typing.SupportsIndex = 0.001, tol: typing.SupportsFloat | typing.SupportsIndex = 1e-12, max_iter: typing.SupportsInt | typing.SupportsIndex = 1000000) -> dict:
    """
    The paper's solver: v = s = I, fixed step on (v, s), polar re-orthonormalisation of v; divergence is reported in the dict (diverged, message), never as NaNs
    """
def solve_min_norm(G: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], b: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], ridge: typing.SupportsFloat | typing.SupportsIndex = 0.0, penalty: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, rtol: typing.SupportsFloat | typing.SupportsIndex = 1e-10, blocks: collections.abc.Sequence[typing.Annotated[numpy.typing.ArrayLike, numpy.int64]] | None = None) -> numpy.typing.NDArray[numpy.float64]:
    """
    The minimum-norm θ minimising ½θᵀGθ − bᵀθ + (ridge/2)Σ_t w_t θ_t² for symmetric PSD G (e.g. G = ZᵀZ,
    b = Zᵀr; w = penalty, default all 1): the minimum-norm least-squares solution of H = G + ridge·diag(w)
    with a relative rank cut-off (docs/design/lga_batch.md §4), the solve of solver='exact'. A pivoted
    Cholesky keeps a parameter in the basis while its Schur diagonal exceeds rtol·max_t H_tt; the
    directions below are null (0), the others are solved exactly. Parameters with G_tt = 0 are 0.
    blocks: optional disjoint groups of parameter indices with G[I_a, I_b] = 0 for a != b (checked), e.g.
    the per-action parameters of one-hot actions: each is factored on its own and only the others form
    a dense Schur complement (the same solution, up to rounding, at a fraction of the cost).
    ValueError for bad shapes or non-finite input, RuntimeError if the factorisation breaks down.
    """
def solve_statistics_min_norm(statistics: ..., ridge: typing.SupportsFloat | typing.SupportsIndex = 0.0, constant_feature: typing.SupportsInt | typing.SupportsIndex = -1, rtol: typing.SupportsFloat | typing.SupportsIndex = 1e-10, null_space: str = 'per-block') -> dict:
    """
    The exact solve of solver='exact' on the statistics: θ minimising (1/2N)‖Zθ − r‖² + (ridge/2)Σ_t w_t θ_t²
    (w: ridge_penalty(statistics, constant_feature)), minimum-norm among the minimisers, with the
    per-action blocks of G eliminated first (docs/design/lga_batch.md §4). null_space: 'per-block' (the
    default: a parameter dropped inside a block gets its block's null direction) or 'whole' (every null
    direction solved against the whole basis, the reference). Returns {'theta', 'rank', 'n_active',
    'n_null_in_blocks', 'n_null_in_rest', 'factor_seconds', 'project_seconds'} (the seconds: the
    factorisation with the basic solve, and the null-space projection).
    """
HAND_RADIUS: float = 0.10416666666666667
OBJECT_RADIUS: float = 0.1
R6B_N_FEATURES: int = 136
REACHING_REWARD_NORMALISER: float = 0.8564
REACHING_SIGMA_DELTA_RATIO: float = 10.0
SALIENCY_NORMALISER: float = 0.644
SEGMENT_MARGIN: float = 0.020833333333333332
__version__: str = '0.1.0'
