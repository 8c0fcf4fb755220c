"""data_synth._random: substreams are reproducible and independent."""

from __future__ import annotations

import numpy as np

from data_synth._random import substreams


def test_substreams_are_reproducible_and_distinct():
    a = [g.random(5) for g in substreams(np.random.default_rng(3), 4)]
    b = [g.random(5) for g in substreams(np.random.default_rng(3), 4)]
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)
    assert len({tuple(x) for x in a}) == 4
    c = [g.random(5) for g in substreams(np.random.default_rng(4), 4)]
    assert not np.array_equal(a[0], c[0])


def test_drawing_more_from_one_stream_leaves_the_others_alone():
    first, second = substreams(np.random.default_rng(0), 2)
    first.random(1000)
    _, again = substreams(np.random.default_rng(0), 2)
    np.testing.assert_array_equal(second.random(10), again.random(10))
