"""gaitlift: 3D leg motion from the 2D tracks of a walking person seen by one
calibrated camera, exported as BVH and glTF clips.

The numbers are the command line's, bit for bit: the same code solves them.

Example::

    import numpy as np
    import gaitlift

    tracks = gaitlift.read_tracks("tracks.csv")          # or OpenPose / DeepLabCut / MediaPipe
    joints = gaitlift.reconstruct(tracks, tracks.times, camera="camera.yaml", thigh=0.44, shank=0.42)
    print(joints.report["quality"]["summary"])
    knee = joints["LKnee"]                               # (F, 3) metres, world frame (+Y up, floor y = 0)
    gaitlift.write_bvh("walk.bvh", joints)
    gaitlift.write_gltf("walk.glb", joints)
    assert gaitlift.diff("walk.bvh", "walk.bvh").equal

Errors are raised as :class:`InputError` (what the command line reports with
exit code 2) or :class:`QualityGateError` (exit code 4: the fit is not a
walking person; ``force=True`` returns it anyway), with the command line's
messages.
"""
import os as _os
import sys as _sys

try:  # Debian's numpy when this interpreter has none of its own (e.g. a pyenv Python 3.11).
    import numpy as _np
except ImportError:  # pragma: no cover - depends on the machine
    for _dir in ("/usr/lib/python3/dist-packages",):
        if _os.path.isdir(_dir) and _dir not in _sys.path:
            _sys.path.append(_dir)
    import numpy as _np

from . import _gaitlift

__all__ = ["Error", "InputError", "QualityGateError", "Joints", "Tracks", "DiffResult", "reconstruct", "read_tracks",
           "retarget", "write_bvh", "write_gltf", "diff"]


class Error(Exception):
    """A gaitlift failure (an internal one when raised as this class itself)."""


class InputError(Error, ValueError):
    """Bad input or options: the command line's exit code 2, with its message."""


class QualityGateError(Error):
    """The fit is not a walking person (the command line's exit code 4)."""


_gaitlift.set_exceptions(Error, InputError, QualityGateError)


class Tracks(dict):
    """Joint name -> (F, 2) pixels (NaN where not seen), with ``frames``,
    ``times`` (seconds) and the reader's ``warnings``."""

    def __init__(self, points, frames, times, warnings=()):
        super().__init__(points)
        self.frames = _np.asarray(frames, dtype=_np.int64)
        self.times = _np.asarray(times, dtype=float)
        self.warnings = list(warnings)


class Joints(dict):
    """Joint name -> (F, 3) world positions (metres, +Y up, floor at y = 0;
    leg length 1 when normalised), with ``frames``, ``times`` and the solve's
    ``report`` (limb lengths, RMS, outliers, the quality verdict)."""

    def __init__(self, positions, frames, times, report=None):
        super().__init__(positions)
        self.frames = _np.asarray(frames, dtype=_np.int64)
        self.times = _np.asarray(times, dtype=float)
        self.report = report or {}


class DiffResult:
    """Keyframes of two BVH or two glTF files compared: ``equal``, the
    one-line ``summary`` and the ``json`` text of ``gaitlift diff``."""

    def __init__(self, equal, summary, json):
        self.equal, self.summary, self.json = equal, summary, json

    def __bool__(self):
        return self.equal

    def __repr__(self):
        return f"DiffResult(equal={self.equal})"


def _points(tracks):
    return {str(k): _np.asarray(v, dtype=float) for k, v in tracks.items()}


def reconstruct(tracks, times=None, camera=None, thigh=None, shank=None, height=None, frames=None, **options):
    """3D legs from 2D tracks, as ``gaitlift reconstruct`` solves them.

    tracks: joint name (``LHip``, ``LKnee``, ``LAnkle``, ``LHeel``, ``LToe``,
    ``RHip``, ...) -> (F, 2) pixel array, NaN where not seen; a
    :class:`Tracks` brings its own frames and times. times: (F,) seconds, else
    frame / fps. camera: a camera file's path, or a dict in OpenCV's JSON form
    (``image_width``, ``image_height``, ``camera_matrix``,
    ``distortion_coefficients``, optional ``rotation_matrix``/``rvec`` and
    ``translation``/``tvec``). thigh, shank: metres (both), or height.
    options: the command line's solve options, '-' as '_' (``noise_px``,
    ``fps``, ``solver``, ``threads``, ``keep_swaps``, ``force``, ``frames``
    as "FIRST:LAST", ``prior_splay_deg``, ...).

    Returns :class:`Joints`. Raises :class:`InputError` or
    :class:`QualityGateError`.

    >>> joints = reconstruct({"LHip": lhip, "LKnee": lknee, "LAnkle": lankle},
    ...                      camera="camera.yaml", thigh=0.44, shank=0.42)
    """
    if isinstance(tracks, Tracks):
        times = tracks.times if times is None else times
        frames = tracks.frames if frames is None else frames
    if frames is not None:
        frames = [int(f) for f in frames]
    positions, report, out_frames, out_times = _gaitlift.reconstruct(
        _points(tracks), None if times is None else _np.asarray(times, dtype=float), camera, thigh, shank, height,
        frames, **options)
    return Joints(positions, out_frames, out_times, report)


def read_tracks(path, format="auto", keypoints="auto", joint_map="", fps=30.0, camera=None, image_size=None):
    """Tracks from a file or folder: the canonical tracks CSV, OpenPose JSON,
    DeepLabCut CSV or MediaPipe landmarks (their image size from ``camera`` or
    ``image_size=(w, h)``), as every command reads them. Returns
    :class:`Tracks`."""
    points, frames, times, warnings = _gaitlift.read_tracks(_os.fspath(path), format, keypoints, joint_map, float(fps),
                                                           camera, image_size)
    return Tracks(points, frames, times, warnings)


def _joints_args(joints):
    frames = getattr(joints, "frames", None)
    times = getattr(joints, "times", None)
    return (_points(joints), None if times is None else [float(t) for t in times],
            None if frames is None else [int(f) for f in frames])


def retarget(joints, skeleton="mixamo", skeleton_map="", arm_swing=False):
    """Drives an avatar (``mixamo``, ``mixamorig``, ``cmu``) or a rig file with
    the joints and returns the driven skeleton's hip, knee, ankle and toe
    joints (:class:`Joints`), as ``--joints-out`` writes them."""
    positions, times, frames = _joints_args(joints)
    out = _gaitlift.retarget(positions, times, frames, _os.fspath(skeleton), skeleton_map, bool(arm_swing))
    return Joints(out, getattr(joints, "frames", range(len(next(iter(out.values()))))),
                  getattr(joints, "times", []))


def write_bvh(path, joints, skeleton="mixamo", skeleton_map="", arm_swing=False, units="m", order="ZXY"):
    """Writes the joints as a BVH clip (atomically), as ``gaitlift retarget -o
    PATH.bvh`` does: the same bytes."""
    positions, times, frames = _joints_args(joints)
    _gaitlift.write(_os.fspath(path), positions, times, frames, _os.fspath(skeleton), skeleton_map, bool(arm_swing),
                    units, order, True)


def write_gltf(path, joints, skeleton="mixamo", skeleton_map="", arm_swing=False, mesh=True):
    """Writes the joints as a glTF clip (.glb, or .gltf with its .bin), as
    ``gaitlift retarget -o PATH`` does."""
    positions, times, frames = _joints_args(joints)
    _gaitlift.write(_os.fspath(path), positions, times, frames, _os.fspath(skeleton), skeleton_map, bool(arm_swing),
                    "m", "ZXY", bool(mesh))


def diff(a, b, tol_pos=1e-5, tol_rot=1e-3):
    """Compares the keyframes of two BVH or two glTF files, as ``gaitlift
    diff``. Returns :class:`DiffResult`."""
    return DiffResult(*_gaitlift.diff(_os.fspath(a), _os.fspath(b), float(tol_pos), float(tol_rot)))
