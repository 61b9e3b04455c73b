"""
lga_cpp._core: the compiled core of Latent Goal Analysis (Rolf & Asada)
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['HAND_RADIUS', 'OBJECT_RADIUS', 'PlanarArm', 'R6BReader', 'R6BWriter', 'R6B_N_FEATURES', 'SALIENCY_NORMALISER', 'SEGMENT_MARGIN', 'SaliencyReward', 'SceneRenderer']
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
    Streaming reader of Yahoo! R6B click logs (plain or gzip); see lga_cpp.r6b.R6BReader.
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
    def write(self, timestamps: typing.Annotated[numpy.typing.ArrayLike, numpy.int64], displayed: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], clicks: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], feature_indptr: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], feature_indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], pool_indptr: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], pool_indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32]) -> None:
        ...
    @property
    def events_written(self) -> int:
        ...
class SaliencyReward:
    """
    The visual-saliency reward of the reaching experiment.
    
    L0 = image, L(k+1) = pyrDown(Lk) (48, 24, 12, 6, 3); Uk = pyrUp^k(Lk); S = Σ_{i<j} |Ui − Uj|;
    Ŝ = GaussianBlur(S, σ = 10, BORDER_CONSTANT); r = max Ŝ / C. `renderer` defaults to SceneRenderer().
    The constructor calls cv::setNumThreads(1) when single_threaded (a process-wide OpenCV setting).
    """
    def __init__(self, renderer: ... = None, levels: typing.SupportsInt | typing.SupportsIndex = 5, sigma: typing.SupportsFloat | typing.SupportsIndex = 10.0, constant_border: bool = True, normaliser: typing.SupportsFloat | typing.SupportsIndex = 0.644, single_threaded: bool = True) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def maps(self) -> dict:
        """
        Intermediate maps of the last score()/reward() call (copies): image, levels Lk, upsampled Uk, saliency S, smoothed Ŝ, argmax (col, row), max_saliency, reward.
        """
    def reward(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], o: typing.Any = None) -> float:
        """
        Render posture q with the object at o (None: absent) and score.
        """
    def rewards(self, Q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], O: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.float64]:
        """
        Rewards of the postures Q (N, 3) with objects O (N, 2) or one object (2,)/(1, 2); GIL released.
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
    
    Pixel (col, row) = (24 + 24x, 24 − 24y). Arm layer: three 1-px anti-aliased segments and a hand disk
    of radius 2.5 px at intensity 0.5, combined by max; object layer: a disk of radius 2.4 px at 1.0;
    image = arm layer + object layer (overlap reaches 1.5). render() returns a float32 copy.
    """
    def __init__(self, arm: PlanarArm = None, size: typing.SupportsInt | typing.SupportsIndex = 48, pixels_per_unit: typing.SupportsFloat | typing.SupportsIndex = 24.0, hand_radius_px: typing.SupportsFloat | typing.SupportsIndex = 2.5, object_radius_px: typing.SupportsFloat | typing.SupportsIndex = 2.4, arm_intensity: typing.SupportsFloat | typing.SupportsIndex = 0.5, object_intensity: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> None:
        ...
    def __repr__(self) -> str:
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
HAND_RADIUS: float = 0.10416666666666667
OBJECT_RADIUS: float = 0.1
R6B_N_FEATURES: int = 136
SALIENCY_NORMALISER: float = 0.644
SEGMENT_MARGIN: float = 0.020833333333333332
__version__: str = '0.1.0'
