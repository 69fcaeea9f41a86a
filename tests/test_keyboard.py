import math

import numpy as np
import pretty_midi
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pianohand.errors import ConfigError
from pianohand.keyboard import Keyboard, is_black, note_name, parse_note


def test_presets_ranges_and_counts():
    full = Keyboard.preset("full")
    assert (full.lowest, full.highest, full.n_keys, full.n_white) == (21, 108, 88, 52)
    pc = Keyboard.preset("pc-200")
    assert (pc.lowest, pc.highest, pc.n_keys) == (36, 84, 49)
    assert Keyboard.parse("C2-C6") == pc
    assert Keyboard.parse("36..84") == pc
    assert math.isclose(full.width, 52 * 0.0235)


def test_names_follow_pretty_midi():
    for n in range(21, 109):
        assert note_name(n) == pretty_midi.note_number_to_name(n)
        assert parse_note(note_name(n)) == n
    assert parse_note("Bb3") == 58 and parse_note("60") == 60


@pytest.mark.parametrize("bad", ["bogus", "108-21", "61-72", "C4-C#5", "200-300"])
def test_bad_ranges_are_clear_errors(bad):
    with pytest.raises(ConfigError) as err:
        Keyboard.parse(bad)
    assert "\n" not in str(err.value)


def test_white_key_pitch_and_cutouts():
    kb = Keyboard.preset("full")
    whites = [k for k in kb.keys if not k.black]
    xs = np.array([k.center_x for k in whites])
    assert np.allclose(np.diff(xs), 0.0235)

    # Back part of C is cut on the right, E on the left, D on both; A0 has no left neighbour.
    def back(k):
        b = k.boxes[1]
        return b.center[0] - b.half_size[0], b.center[0] + b.half_size[0]

    def front(k):
        b = k.boxes[0]
        return b.center[0] - b.half_size[0], b.center[0] + b.half_size[0]

    c, d, e = kb.key(60), kb.key(62), kb.key(64)
    assert math.isclose(back(c)[0], front(c)[0]) and back(c)[1] < front(c)[1] - 0.005
    assert back(d)[0] > front(d)[0] + 0.002 and back(d)[1] < front(d)[1] - 0.002
    assert back(e)[0] > front(e)[0] + 0.005 and math.isclose(back(e)[1], front(e)[1])
    a0 = kb.key(21)
    assert math.isclose(back(a0)[0], front(a0)[0])
    top = kb.key(108)
    assert math.isclose(back(top)[1], front(top)[1]) and math.isclose(back(top)[0], front(top)[0])


def test_black_keys_dimensions_and_positions():
    kb = Keyboard.preset("full")
    d = kb.dims
    for k in kb.keys:
        if k.black:
            assert 0.010 <= 2 * k.boxes[0].half_size[0] <= 0.013
            assert 0.090 <= k.length <= 0.095
            assert math.isclose(k.site[2], d.black_rise)
            lower, upper = kb.key(k.note - 1), kb.key(k.note + 1)
            assert lower.center_x < k.center_x < upper.center_x
    # White key front edges drop 10 mm at the stop.
    assert math.isclose(kb.key(60).front_travel, 0.010)


@given(lo=st.integers(0, 127), hi=st.integers(0, 127))
@settings(max_examples=200, deadline=None)
def test_any_white_range_builds_or_fails_clearly(lo, hi):
    if lo <= hi and not is_black(lo) and not is_black(hi):
        kb = Keyboard(lo, hi)
        assert kb.n_keys == hi - lo + 1
        sites = kb.site_positions()
        assert np.all(np.diff(sites[:, 0]) > 0)  # keys strictly left to right
        for k in kb.keys:  # back parts never overlap a neighbouring black key
            if not k.black:
                b = k.boxes[1]
                assert b.half_size[0] > 0.003
    else:
        with pytest.raises(ConfigError):
            Keyboard(lo, hi)
