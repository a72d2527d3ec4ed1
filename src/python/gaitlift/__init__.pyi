# Type stubs of the gaitlift package (see __init__.py for the documentation).
import os
from typing import Any, Dict, Iterable, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

PathLike = Union[str, "os.PathLike[str]"]
CameraSpec = Union[PathLike, Mapping[str, Any]]

class Error(Exception): ...
class InputError(Error, ValueError): ...
class QualityGateError(Error): ...

class Tracks(Dict[str, npt.NDArray[np.float64]]):
    frames: npt.NDArray[np.int64]
    times: npt.NDArray[np.float64]
    warnings: list[str]
    def __init__(self, points: Mapping[str, npt.ArrayLike], frames: Sequence[int], times: Sequence[float],
                 warnings: Iterable[str] = ...) -> None: ...

class Joints(Dict[str, npt.NDArray[np.float64]]):
    frames: npt.NDArray[np.int64]
    times: npt.NDArray[np.float64]
    report: Dict[str, Any]
    def __init__(self, positions: Mapping[str, npt.ArrayLike], frames: Sequence[int], times: Sequence[float],
                 report: Optional[Dict[str, Any]] = ...) -> None: ...

class DiffResult:
    equal: bool
    summary: str
    json: str
    def __bool__(self) -> bool: ...

def reconstruct(tracks: Mapping[str, npt.ArrayLike], times: Optional[npt.ArrayLike] = ...,
                camera: Optional[CameraSpec] = ..., thigh: Optional[float] = ..., shank: Optional[float] = ...,
                height: Optional[float] = ..., frames: Optional[Sequence[int]] = ..., **options: Any) -> Joints: ...
def read_tracks(path: PathLike, format: str = ..., keypoints: str = ..., joint_map: str = ..., fps: float = ...,
                camera: Optional[CameraSpec] = ..., image_size: Optional[Tuple[int, int]] = ...) -> Tracks: ...
def retarget(joints: Mapping[str, npt.ArrayLike], skeleton: PathLike = ..., skeleton_map: str = ...,
             arm_swing: bool = ...) -> Joints: ...
def write_bvh(path: PathLike, joints: Mapping[str, npt.ArrayLike], skeleton: PathLike = ..., skeleton_map: str = ...,
              arm_swing: bool = ..., units: str = ..., order: str = ...) -> None: ...
def write_gltf(path: PathLike, joints: Mapping[str, npt.ArrayLike], skeleton: PathLike = ..., skeleton_map: str = ...,
               arm_swing: bool = ..., mesh: bool = ...) -> None: ...
def diff(a: PathLike, b: PathLike, tol_pos: float = ..., tol_rot: float = ...) -> DiffResult: ...
