"""The chase camera of route movies: behind the point and above it, looking ahead, turning
gently at corners."""

from __future__ import annotations

import numpy as np
import pytest

from vizmo.render.follow import chase_cameras


def test_on_a_straight_way_it_is_behind_and_above_looking_ahead() -> None:
    points = np.column_stack([np.arange(30.0), np.zeros(30), np.zeros(30)])
    cameras = chase_cameras(points, back=10, height=5, ahead=3, window=5)
    assert len(cameras) == 30
    middle = cameras[15]
    assert middle.position == pytest.approx((5.0, 0.0, 5.0))
    assert middle.target == pytest.approx((18.0, 0.0, 0.0))
    assert middle.up == (0.0, 0.0, 1.0)


def test_at_a_corner_it_turns_over_several_frames() -> None:
    east = np.column_stack([np.arange(20.0), np.zeros(20)])
    north = np.column_stack([np.full(20, 19.0), np.arange(1.0, 21.0)])
    points = np.column_stack([np.vstack([east, north]), np.zeros(40)])
    cameras = chase_cameras(points, back=10, height=5, ahead=3, window=9)
    looks = np.array([np.subtract(c.target, c.position)[:2] for c in cameras])
    angles = np.degrees(np.arctan2(looks[:, 1], looks[:, 0]))
    assert angles[0] == pytest.approx(0.0) and angles[-1] == pytest.approx(90.0)
    assert np.all(np.diff(angles) >= -1e-9)  # it only turns one way
    assert np.max(np.diff(angles)) < 30  # and never at once
    assert np.count_nonzero(np.diff(angles) > 1) >= 5


def test_a_point_that_stands_still_is_looked_at_from_the_south() -> None:
    (camera,) = chase_cameras(np.array([[1.0, 2.0, 0.0]]), back=10, height=5, ahead=0)
    assert camera.position == pytest.approx((1.0, -8.0, 5.0))
    with pytest.raises(ValueError, match=r"\(T, 3\)"):
        chase_cameras(np.zeros((3, 2)), back=1, height=1, ahead=1)
