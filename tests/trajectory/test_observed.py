"""The observed motion: the path retimed with the video's contact-set times."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.errors import InputError
from pipeline.route import Route
from pipeline.trajectory import observed_knots, observed_motion


def _route(times) -> Route:
    holds = [{"id": str(i), "position": (0.1 * i, 0.5 + 0.3 * i, 0.0)} for i in range(6)]
    sets = [["0", "1", "2", "3"], ["0", "1", "4", "3"], ["0", "1", "4", "5"]]
    return Route(
        holds=holds,
        contact_sets=[
            {**dict(zip(("RF", "LF", "RH", "LH"), s, strict=True)), "t_start": a, "t_end": b}
            for s, (a, b) in zip(sets, times, strict=True)
        ],
    )


class _LinearPath:
    s_keys = np.array([0.0, 0.5, 1.0])

    def __call__(self, s):
        return np.stack([s, 2 * s], axis=-1)


def test_holds_keep_the_keypose_and_moves_are_monotone():
    route = _route([(1.0, 2.0), (2.6, 4.0), (4.5, 5.0)])
    t, s, q = observed_motion(route, _LinearPath(), fps=50.0)
    assert t[0] == pytest.approx(1.0) and t[-1] == pytest.approx(5.0, abs=0.02)
    np.testing.assert_allclose(s[(t >= 1.0) & (t <= 2.0)], 0.0, atol=1e-12)
    np.testing.assert_allclose(s[(t >= 2.6) & (t <= 4.0)], 0.5, atol=1e-12)
    assert np.all(np.diff(s) >= -1e-12) and s[-1] == pytest.approx(1.0)
    np.testing.assert_allclose(q[:, 1], 2 * s)


def test_zero_length_holds_keep_knots_increasing_and_missing_times_are_errors():
    t, s = observed_knots(_route([(1.0, 1.0), (1.0, 2.0), (3.0, 3.0)]), np.array([0.0, 0.5, 1.0]))
    assert np.all(np.diff(t) > 0) and s.tolist() == [0.0, 0.0, 0.5, 0.5, 1.0, 1.0]
    route = Route(
        holds=[{"id": "a", "position": (0, 1, 0)}, {"id": "b", "position": (0, 2, 0)}],
        contact_sets=[[None, None, "a", None], [None, None, "b", None]],
    )
    with pytest.raises(InputError, match="contact set 1 has no observed t_start"):
        observed_knots(route, np.array([0.0, 1.0]))
