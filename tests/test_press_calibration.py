"""pianohand.press.calibration: reading a press model's calibration."""

import pytest

from pianohand.press.calibration import calibration_summary, choose, played_range, release_delays, table, usable


def test_calibration_picks_the_usable_press_that_played_closest(calibration):
    cal = calibration
    assert usable(cal["fingers"]["ff"]).tolist() == [False, True, True, False]
    assert choose(cal, "ff", 31) == 2 and choose(cal, "ff", 5) == 1  # 0 and unreleased presses never chosen
    assert choose(cal, "mf", 31) is None and played_range(cal, "mf") is None
    assert played_range(cal, "ff") == (18, 33)
    assert release_delays(cal, "ff", 1) == ((0.15, 0.09),)
    summary = calibration_summary(cal)["ff"]
    assert (summary["low"], summary["high"]) == (18, 33)
    assert summary["mae"] == pytest.approx(sum(min(abs(18 - v), abs(33 - v)) for v in range(18, 34)) / 16)


def test_presses_that_do_not_stay_down_when_held_briefly_are_not_chosen():
    nan = float("nan")
    cal = {
        "hold": 0.6,
        "lift": 0.08,
        "short_holds": [0.03, 0.15],
        "fingers": {
            "ff": {
                "input": [10, 20, 30],
                "played": [18, 30, 31],
                "delay": [0.3, 0.25, 0.2],
                "release": [0.09, 0.08, 0.1],
                "release_short": [[0.1, 0.09], [nan, 0.09], [0.12, 0.11]],
            }
        },
    }
    assert choose(cal, "ff", 30) == 2 and choose(cal, "ff", 20) == 0
    assert played_range(cal, "ff") == (18, 31)
    assert release_delays(cal, "ff", 2) == ((0.03, 0.12), (0.15, 0.11), (0.6, 0.1))


def test_black_keys_use_their_own_calibration_where_it_plays_above_the_floor(calibration):
    nan = float("nan")
    black = {
        "ff": {"input": [10, 20], "played": [40, 60], "delay": [0.2, 0.15], "release": [0.1, 0.1]},
        # Every press at the sensor's floor, or silent: the white rows serve.
        "th": {"input": [10, 20], "played": [1, 0], "delay": [0.4, nan], "release": [0.1, nan]},
    }
    cal = {**calibration, "black": black}
    cal["fingers"]["th"] = calibration["fingers"]["ff"]
    assert table(cal, "ff", black=True) is black["ff"] and table(cal, "ff") is cal["fingers"]["ff"]
    assert table(cal, "th", black=True) is cal["fingers"]["th"]
    assert played_range(cal, "ff", black=True) == (40, 60) and played_range(cal, "ff") == (18, 33)
    assert choose(cal, "ff", 55, black=True) == 1 and choose(cal, "ff", 55) == 2
    assert table(calibration, "ff", black=True) is calibration["fingers"]["ff"]  # no black rows at all
    assert calibration_summary(cal, black=True)["ff"]["high"] == 60
