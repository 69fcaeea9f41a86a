from hypothesis import given
from hypothesis import strategies as st

from pianohand.motion import smoothstep5


@given(st.floats(-1.0, 2.0))
def test_smoothstep5_bounds_and_ends(s):
    v = float(smoothstep5(s))
    assert 0.0 <= v <= 1.0
    assert smoothstep5(0.0) == 0.0 and smoothstep5(1.0) == 1.0
    if s <= 0.0:
        assert v == 0.0
    if s >= 1.0:
        assert v == 1.0
