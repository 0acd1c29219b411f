"""A camera that follows a moving point, as a chase camera does: behind it and above, looking
a little ahead along its way. Both the point and its heading are smoothed over a window of
frames, so that a polyline's corners turn the camera gently rather than at once."""

from __future__ import annotations

import numpy as np

from vizmo.render.job import CameraState


def _smoothed(values: np.ndarray, window: int) -> np.ndarray:
    """Each row the mean of the ``window`` rows around it, the ends held."""
    if window <= 1 or len(values) < 2:
        return values
    half = window // 2
    padded = np.concatenate(
        [np.repeat(values[:1], half, 0), values, np.repeat(values[-1:], half, 0)]
    )
    sums = np.cumsum(np.concatenate([np.zeros((1, values.shape[1])), padded]), axis=0)
    means: np.ndarray = (sums[2 * half + 1 :] - sums[: -2 * half - 1]) / (2 * half + 1)
    return means


def _headings(points: np.ndarray, window: int) -> np.ndarray:
    """Unit ground (x, y) directions of travel; where the point stands still, the last one it
    had (or the first it will have)."""
    ahead = points[np.minimum(np.arange(len(points)) + max(window, 1), len(points) - 1), :2]
    step = ahead - points[:, :2]
    length = np.hypot(step[:, 0], step[:, 1])
    moving = length > 1e-9
    if not moving.any():
        return np.tile([0.0, 1.0], (len(points), 1))
    index = np.where(moving, np.arange(len(points)), 0)
    index = np.maximum.accumulate(index)
    index[: np.argmax(moving)] = np.argmax(moving)
    unit = step[index] / length[index, None]
    smooth = _smoothed(unit, window)
    norms = np.maximum(np.hypot(smooth[:, 0], smooth[:, 1]), 1e-9)
    headings: np.ndarray = smooth / norms[:, None]
    return headings


def chase_cameras(
    points: np.ndarray,
    *,
    back: float,
    height: float,
    ahead: float,
    window: int = 9,
    fov: float = 50.0,
) -> tuple[CameraState, ...]:
    """One camera per row of ``points`` ((T, 3), z up): ``back`` behind the point and
    ``height`` above it, looking at the ground ``ahead`` in front of it."""
    points = np.asarray(points, np.float64)
    if points.ndim != 2 or points.shape[1] != 3 or not len(points):
        raise ValueError("points are a (T, 3) array of at least one row")
    heading = np.column_stack([_headings(points, window), np.zeros(len(points))])
    centre = _smoothed(points, window)
    eyes = centre - back * heading + [0.0, 0.0, height]
    targets = centre + ahead * heading
    return tuple(
        CameraState(position=(e[0], e[1], e[2]), target=(t[0], t[1], t[2]), fov=fov)
        for e, t in zip(eyes.tolist(), targets.tolist(), strict=True)
    )
