"""Animations of solutions (GIF or MP4 by the file's suffix, written by imageio).

- :func:`orbit`: one solution seen from a camera that turns about the view's vertical axis,
  and :func:`fly`: along a path through waypoint cameras -- the radiosities stay put while
  the viewer moves (view independence, section II.3 of the original paper).
- :func:`convergence`: the states of an iterative solve, frame by frame, all at the final
  solution's exposure, so light is seen to spread (progressive refinement's shots, Cohen 1988).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import RenderError
from ..files import replacing
from ..records import Camera, Solution
from .views import render_frames

FORMATS = (".gif", ".mp4")
MAX_FRAMES = 10_000      # ten minutes at 16 frames a second; each frame is a whole render
MAX_FPS = 120


def _check_frames(frames, least: int) -> None:
    if isinstance(frames, bool) or not isinstance(frames, (int, np.integer)) or \
            not least <= frames <= MAX_FRAMES:
        raise RenderError(f"frames is {frames!r}; give a whole number from {least} to "
                          f"{MAX_FRAMES}")


def orbit_cameras(camera: Camera, frames: int = 36, degrees: float = 360.0) -> list[Camera]:
    """``frames`` cameras whose eyes turn ``degrees`` about the vertical line through
    ``camera.target`` (the up axis), at the camera's own height and distance."""
    _check_frames(frames, 1)
    if not isinstance(camera, Camera):
        raise RenderError(f"orbit's camera is {camera!r}, not a prosim Camera")
    if isinstance(degrees, bool) or not isinstance(degrees, (int, float, np.number)) or \
            not np.isfinite(degrees):
        raise RenderError(f"degrees is {degrees!r}; give the angle to turn through, e.g. 360")
    eye, target = np.asarray(camera.eye), np.asarray(camera.target)
    up = np.asarray(camera.up) / np.linalg.norm(camera.up)
    offset = eye - target
    along = (offset @ up) * up
    across = offset - along
    side = np.cross(up, across)
    cameras = []
    for angle in np.radians(np.linspace(0, degrees, frames, endpoint=degrees % 360 != 0)):
        turned = target + along + np.cos(angle) * across + np.sin(angle) * side
        cameras.append(Camera(tuple(turned), camera.target, camera.up, camera.fov))
    return cameras


def path_cameras(waypoints, frames: int = 48) -> list[Camera]:
    """``frames`` cameras along a path through the given cameras: eye, target and field of
    view move piecewise linearly, at a constant speed of the eye where it moves (a
    fly-through); ``up`` is the first waypoint's."""
    waypoints = list(waypoints)
    if len(waypoints) < 2:
        raise RenderError("a camera path needs at least two waypoint cameras")
    _check_frames(frames, 2)
    eyes = np.array([c.eye for c in waypoints])
    targets = np.array([c.target for c in waypoints])
    fovs = np.array([c.fov for c in waypoints])
    legs = np.linalg.norm(np.diff(eyes, axis=0), axis=1) + \
        1e-9 * np.linalg.norm(np.diff(targets, axis=0), axis=1) + 1e-12
    at = np.concatenate([[0], np.cumsum(legs)])
    where = np.linspace(0, at[-1], frames)
    pick = lambda values: np.stack([np.interp(where, at, v) for v in np.atleast_2d(values.T)],
                                   axis=-1)
    return [Camera(tuple(e), tuple(t), waypoints[0].up, float(f[0]))
            for e, t, f in zip(pick(eyes), pick(targets), pick(fovs[:, None]))]


def fly(solution: Solution, filename, waypoints, frames: int = 48, fps: float = 12,
        **options) -> Path:
    """Write a fly-through of ``solution`` along the waypoint cameras (see
    :func:`path_cameras`); ``options`` go to :func:`prosim.render.render_frames`."""
    images = render_frames(solution, path_cameras(waypoints, frames), **options)
    return write(images, filename, fps)


def orbit(solution: Solution, filename, frames: int = 36, degrees: float = 360.0,
          fps: float = 12, camera: Camera | None = None, **options) -> Path:
    """Write an animation of ``solution`` seen from cameras turning about the view's target.

    ``camera``: where to start (default the scene's). ``options`` go to
    :func:`prosim.render.render_frames` (shading, size, exposure ...). Returns the path."""
    start = camera or solution.patches.camera
    if start is None:
        raise RenderError("give a camera to turn (these patches carry none)")
    images = render_frames(solution, orbit_cameras(start, frames, degrees), **options)
    return write(images, filename, fps)


def convergence(solution: Solution, filename, frames: int = 60, fps: float = 8,
                camera: Camera | None = None, **options) -> Path:
    """Write an animation of ``solution.states`` (solve with ``keep_states=True``): at most
    ``frames`` of them, evenly spaced from the first to the last, at the exposure of the
    converged radiosity. Returns the path."""
    if not solution.states:
        raise RenderError("this solution kept no states; solve with keep_states=True (and for "
                          "progressive refinement shots_per_step=... to set the frames)")
    _check_frames(frames, 2)
    pick = np.unique(np.linspace(0, len(solution.states) - 1, frames).round().astype(int))
    images = render_frames(solution, [camera], radiosities=[solution.states[k] for k in pick],
                           **options)
    return write(images, filename, fps)


def write(images, filename, fps: float = 12) -> Path:
    """Frames (list of (h, w, 3) uint8) to a GIF or MP4 (by suffix)."""
    import imageio.v2 as imageio

    path = Path(filename)
    if path.suffix.lower() not in FORMATS:
        raise RenderError(f"{path}: animations are written as {' or '.join(FORMATS)}")
    if isinstance(fps, bool) or not isinstance(fps, (int, float, np.number)) or \
            not 0 < fps <= MAX_FPS:
        raise RenderError(f"fps is {fps!r}; give a frame rate above 0 and at most {MAX_FPS}")
    if path.suffix.lower() == ".gif":
        with replacing(path) as part:
            imageio.mimsave(part, images, duration=1000 / fps, loop=0)
        return path
    import warnings
    with warnings.catch_warnings():
        # imageio-ffmpeg starts ffmpeg as a subprocess, which execs at once: jax's warning
        # about forking a multithreaded process does not apply to it
        warnings.filterwarnings("ignore", message="os.fork", category=RuntimeWarning)
        with replacing(path) as part:
            imageio.mimsave(part, _padded(images, MACRO_BLOCK), fps=fps,
                            macro_block_size=MACRO_BLOCK)
    return path


MACRO_BLOCK = 16      # H.264 codes frames in blocks of 16 pixels


def _padded(images, block: int) -> list:
    """Frames (h, w, 3) padded with black at the bottom and right to multiples of ``block``:
    the codec takes them whole, where it would resize them (and warn)."""
    h, w = np.asarray(images[0]).shape[:2]
    rows, columns = -h % block, -w % block
    if not rows and not columns:
        return list(images)
    return [np.pad(np.asarray(image), ((0, rows), (0, columns), (0, 0))) for image in images]
