"""Type stubs of rational_motion (the native module is rational_motion._rational_motion)."""

from os import PathLike
from typing import List, Literal, Optional, Sequence, Tuple, TypedDict, Union

from typing_extensions import NotRequired

import numpy as np
import numpy.typing as npt

_Array = npt.NDArray[np.float64]
_ArrayLike = npt.ArrayLike
_Path = Union[str, "PathLike[str]"]
_Poses = Union["Trajectory", _ArrayLike, Tuple[_ArrayLike, _ArrayLike]]
_Knots = Union[Literal["uniform", "average"], str, Sequence[float], _ArrayLike]

DEFAULT_DEGREE: int
DEFAULT_RESOLUTION: int

class MotionError(ValueError):
    """Bad input or options: the message says where and what to change."""

class Trajectory:
    """Poses with optional timestamps (seconds)."""

    def __init__(self, poses: _Poses, times: Optional[_ArrayLike] = None) -> None: ...
    def __len__(self) -> int: ...
    @property
    def times(self) -> Optional[_Array]:
        """Timestamps in seconds, (N,), or None."""
    @property
    def quaternions(self) -> _Array:
        """Unit quaternions x y z w, (N, 4)."""
    @property
    def translations(self) -> _Array:
        """Translations, (N, 3)."""
    @property
    def format(self) -> str:
        """The format read: seed, tum, euroc, kitti, json or mcap."""
    @property
    def notes(self) -> List[str]:
        """What the reader noted: the stamps a tf chain dropped."""
    def matrices(self) -> _Array:
        """The poses as 4x4 matrices, (N, 4, 4)."""

def read_poses(
    path: _Path,
    format: Optional[
        Literal["seed", "tum", "euroc", "kitti", "json", "mcap", "rosbag2", "rosbag1"]
    ] = None,
    *,
    topic: Optional[str] = None,
    tf: Optional[Union[str, Tuple[str, str]]] = None,
) -> Trajectory:
    """Reads a pose file or a ROS bag: MCAP, .db3, ROS 1 or a bag directory (format
    detected unless given; topic: a bag's; tf: "parent:child", a chain of its /tf and
    /tf_static)."""

def write_poses(
    path: _Path,
    poses: _Poses,
    times: Optional[_ArrayLike] = None,
    *,
    format: Optional[Literal["seed", "tum", "euroc", "kitti", "json"]] = None,
) -> None:
    """Writes poses to a pose file, atomically."""

def fit(
    poses: _Poses,
    times: Optional[_ArrayLike] = None,
    *,
    degree: Optional[int] = None,
    ctrl: Optional[int] = None,
    method: Optional[Literal["dq", "polar"]] = None,
    params: Optional[Literal["uniform", "chord", "centripetal", "time"]] = None,
    knots: Optional[_Knots] = None,
    free_ends: bool = False,
    align: bool = True,
    radius: Optional[float] = None,
    smooth: Optional[Union[float, Literal["auto"]]] = None,
    tolerance: Optional[Union[float, Tuple[float, float]]] = None,
    closed: bool = False,
) -> Motion:
    """Interpolates (ctrl = number of poses, the default) or approximates the poses."""

def bspline(
    poses: _Poses,
    *,
    degree: Optional[int] = None,
    method: Optional[Literal["dq", "polar"]] = None,
    knots: Optional[_Knots] = None,
    weights: Optional[Union[str, Sequence[float], _ArrayLike]] = None,
    align: bool = True,
    radius: Optional[float] = None,
    closed: bool = False,
) -> Motion:
    """The motion with the poses as its control points."""

class Excluded(TypedDict):
    outside: int
    in_gaps: int
    gaps: int
    unmatched: int

class Association(TypedDict):
    kind: Literal["spline", "nearest", "index"]
    poses: int
    scored: int
    excluded: Excluded

class Alignment(TypedDict):
    kind: Literal["none", "origin", "se3", "sim3", "posyaw"]
    poses: int
    rotation: _Array
    translation: _Array
    scale: float

class TimeOffset(TypedDict):
    seconds: float
    std: Optional[float]

class Evaluation(TypedDict):
    """What evaluate returns: the keys of motion-cli eval's JSON, and per-pose arrays."""

    metric: Literal["ape", "rpe", "kitti"]
    relation: str
    association: Association
    align: Alignment
    time_offset: TimeOffset
    ground_truth_fit: Optional[str]
    stats: dict[str, float]
    errors: _Array
    error_indices: npt.NDArray[np.int64]
    indices: npt.NDArray[np.int64]
    times: Optional[_Array]
    positions: _Array
    segments: NotRequired[_Array]
    notes: list[str]

def evaluate(
    gt: Union[_Path, _Poses],
    est: Union[_Path, _Poses],
    *,
    metric: Literal["ape", "rpe", "kitti"] = "ape",
    relation: Literal["trans", "rot", "full", "angle-deg", "angle-rad", "point"] = "trans",
    delta: float = 1.0,
    delta_unit: Literal["f", "m", "deg", "rad"] = "f",
    all_pairs: bool = False,
    align: Literal["none", "origin", "se3", "sim3", "posyaw"] = "none",
    up: Optional[Literal["z", "y", "-y"]] = None,
    align_first: Optional[int] = None,
    association: Optional[Literal["spline", "nearest", "index"]] = None,
    t_max_diff: float = 0.01,
    max_gap: Optional[float] = None,
    time_offset: Optional[Union[float, Literal["auto"]]] = None,
    offset_range: float = 1.0,
    input_format: Optional[Literal["seed", "tum", "euroc", "kitti", "json"]] = None,
    degree: Optional[int] = None,
    ctrl: Optional[int] = None,
    method: Optional[Literal["dq", "polar"]] = None,
    params: Optional[Literal["uniform", "chord", "centripetal", "time"]] = None,
    knots: Optional[_Knots] = None,
    free_ends: bool = False,
    no_align: bool = False,
    radius: Optional[float] = None,
    smooth: Optional[Union[float, Literal["auto"]]] = None,
) -> Evaluation:
    """Scores est against gt as motion-cli eval does, with its options and numbers."""

class Motion:
    """A rational B-spline rigid-body motion; u runs over [0, 1]."""

    def sample(
        self, resolution: int = 100, *, spacing: Literal["uniform", "arc"] = "uniform"
    ) -> _Array:
        """(resolution + 1, 4, 4) matrices at u = 0, 1/resolution, .., 1; with
        spacing="arc" at equal arc length along the path (constant speed)."""
    def at(self, u: Union[float, _ArrayLike]) -> _Array:
        """(4, 4) at a number u, (k, 4, 4) at an array of them."""
    def at_times(self, times: _ArrayLike, *, max_gap: Optional[float] = None) -> _Array:
        """(k, 4, 4) at times in seconds (time parameters only); a time in a gap of
        the data (a step longer than max_gap seconds, default ten median steps,
        math.inf for none) is refused as a time outside is."""
    def velocities(
        self,
        resolution: int = 100,
        *,
        u: Optional[_ArrayLike] = None,
        times: Optional[_ArrayLike] = None,
        frame: Literal["world", "body"] = "world",
        max_gap: Optional[float] = None,
        spacing: Literal["uniform", "arc"] = "uniform",
    ) -> _Array:
        """(k, 6): vx vy vz wx wy wz, per second with time parameters; max_gap as at_times. spacing as
        sample's, for the frames of a resolution."""
    def accelerations(
        self,
        resolution: int = 100,
        *,
        u: Optional[_ArrayLike] = None,
        times: Optional[_ArrayLike] = None,
        frame: Literal["world", "body"] = "world",
        max_gap: Optional[float] = None,
        spacing: Literal["uniform", "arc"] = "uniform",
    ) -> _Array:
        """(k, 6): t'' and the angular acceleration; max_gap as at_times. spacing as
        sample's, for the frames of a resolution."""
    def imu(
        self,
        times: _ArrayLike,
        *,
        gravity: Optional[_ArrayLike] = None,
        noise: Optional[_ArrayLike] = None,
        seed: int = 0,
        duration: Optional[float] = None,
        max_gap: Optional[float] = None,
    ) -> _Array:
        """(k, 6): gyroscope then accelerometer, body frame (EuRoC imu0 columns);
        max_gap as at_times."""
    def refine(self, insert: Union[float, _ArrayLike]) -> Motion:
        """The same motion with the knots `insert` inserted (a closed loop stays closed)."""
    @property
    def degree(self) -> int: ...
    @property
    def closed(self) -> bool: ...
    @property
    def method(self) -> Literal["dq", "polar"]: ...
    @property
    def mode(self) -> Literal["interpolation", "approximation", "bspline"]: ...
    @property
    def radius(self) -> float: ...
    @property
    def knots(self) -> _Array: ...
    @property
    def control_points(self) -> _Array:
        """(n, 8) in image-space coordinates."""
    @property
    def weights(self) -> _Array: ...
    @property
    def params(self) -> Optional[_Array]: ...
    @property
    def residuals(self) -> Optional[_Array]:
        """(N, 2): translation error, rotation error in degrees."""
    @property
    def smoothing(self) -> Optional[dict[str, Optional[float]]]:
        """lambda, gcv, rss, trace, data_terms of a smoothed fit."""
    @property
    def flipped(self) -> list[int]: ...
    @property
    def notes(self) -> list[str]: ...
    @property
    def time_span(self) -> Optional[Tuple[float, float]]: ...
    def to_json(
        self,
        resolution: int = 100,
        *,
        velocities: bool = False,
        spacing: Literal["uniform", "arc"] = "uniform",
    ) -> str:
        """The CLI's motion JSON."""
    @staticmethod
    def from_json(text: str) -> Motion:
        """A motion from the CLI's motion JSON."""
    def write(
        self,
        path: _Path,
        *,
        format: Optional[
            Literal["csv", "json", "tum", "euroc", "mcap", "glb", "gltf", "usda"]
        ] = None,
        resolution: int = 100,
        velocities: bool = False,
        spacing: Literal["uniform", "arc"] = "uniform",
        camera: Optional[Literal["opencv", "opengl"]] = None,
        fov: Optional[float] = None,
        duration: float = 5.0,
    ) -> None:
        """Writes the sampled motion as the CLI's -o does, atomically; glTF and USD
        animate a camera (field of view fov degrees, default 50) with camera=."""
