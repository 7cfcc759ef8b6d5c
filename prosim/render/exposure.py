"""The exposure a picture is shown at, from what its camera sees (issue 25's exposure rule).

:func:`prosim.photometry.auto_exposure` weighs the lit surfaces by their area: the brightest
5 % of that area may show white. A camera can see that 5 % large: the glowing glass of
``hollow_pyramid`` is a few square metres of the room and a fifth of its picture. The rule
here weighs each lit patch by the pixels it covers instead, and lowers the exposure until
at most ``SHARE`` of the lit pixels a camera sees would show white (at flat shading):

    exposure = min(auto_exposure, KEY / L_q),  L_q the (1 - SHARE) quantile of the
    luminance of the non-emitting patches, weighted by the pixels each covers.

It only ever lowers the area rule, so a view that sees nothing bright keeps the scene's
exposure (views of one solution look alike, as they should). Lamps may burn out white:
they are not counted. The pixels come from one ray per pixel through an item buffer
(:class:`prosim.formfactors.visibility.Visibility`), seen as the renderer draws them: a
patch from its front only.
"""
from __future__ import annotations

import numpy as np

from ..formfactors.visibility import Visibility
from ..photometry import KEY, LUMINANCE, auto_exposure, weighted_percentile
from ..records import Camera, Patches
from ..scene.environment import default_camera

SHARE = 0.03          # at most this share of the lit pixels a camera sees shows white
SIZE = (160, 120)     # the item buffer of a 4:3 picture: (width, height) pixels
PIXELS = SIZE[0] * SIZE[1]      # about as many, at another picture's aspect


def buffer_size(size) -> tuple[int, int]:
    """The item buffer's (width, height) for a picture of ``size`` (width, height): its
    aspect, about :data:`PIXELS` pixels (the picture's own where it has fewer)."""
    width, height = (int(v) for v in size)
    scale = min(1.0, (PIXELS / (width * height)) ** 0.5)
    return max(1, round(width * scale)), max(1, round(height * scale))


def seen_patches(patches: Patches, camera: Camera, size=SIZE) -> np.ndarray:
    """(height, width) int: the patch each pixel of a ``size`` picture from ``camera``
    shows (a ray through the pixel's centre), -1 where it shows none."""
    width, height = size
    forward, right, true_up = camera.frame()
    half = np.tan(np.radians(camera.fov) / 2)            # the vertical field, as pyvista's
    x = ((np.arange(width) + 0.5) / width * 2 - 1) * half * width / height
    y = (1 - (np.arange(height) + 0.5) / height * 2) * half
    directions = (forward + x[None, :, None] * right + y[:, None, None] * true_up).reshape(-1, 3)
    directions /= np.linalg.norm(directions, axis=1)[:, None]
    origins = np.broadcast_to(np.asarray(camera.eye), directions.shape)
    hit = Visibility.of(patches).first_patch(origins, directions, through_back_faces=True)
    return hit.reshape(height, width)


def view_exposure(patches: Patches, radiosity: np.ndarray, cameras=None,
                  size=SIZE) -> float:
    """The exposure of the rule above for pictures from ``cameras`` (a sequence of Camera;
    default: the scene's camera, as a picture without one is taken): the lowest that any of
    them asks for.

    Parameters
    ----------
    patches : Patches
    radiosity : (n, 3) float
    cameras : sequence of Camera, optional
    size : (width, height)
        The pictures' size: the pixels are counted at its aspect (:func:`buffer_size`).
    """
    if cameras is None:
        cameras = [patches.camera or default_camera(patches.vertices)]
    radiosity = np.asarray(radiosity, float)
    exposure = auto_exposure(patches, radiosity)
    lit = patches.emission.max(axis=1) <= 0
    luminance = radiosity @ LUMINANCE
    for camera in cameras:
        seen = seen_patches(patches, camera, buffer_size(size))
        pixels = np.bincount(seen[seen >= 0], minlength=patches.n).astype(float)
        shown = lit & (pixels > 0)
        if not shown.any():
            continue
        bright = weighted_percentile(luminance[shown], pixels[shown], 100 * (1 - SHARE))
        if bright > 0:
            exposure = min(exposure, KEY / bright)
    return exposure


def white_share(patches: Patches, camera: Camera, image: np.ndarray) -> float:
    """The share of a picture's pixels that show a lit (non-emitting) patch at white, every
    channel 250 or more: what the rule keeps under ``SHARE`` (``image``: (h, w, 3) uint8)."""
    image = np.asarray(image)
    seen = seen_patches(patches, camera, size=(image.shape[1], image.shape[0]))
    lit = (seen >= 0) & (patches.emission.max(axis=1) <= 0)[np.maximum(seen, 0)]
    return float((image.min(axis=2) >= 250)[lit].sum() / max(lit.sum(), 1))
