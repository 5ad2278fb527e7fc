"""iMouse's November-2020 rules, the keyboard rows, the GLFW->keyCode table and the live Clock."""

from __future__ import annotations

import pytest

from shadertoy_local.frame import DEFAULT_DELTA, Clock
from shadertoy_local.input import GLFW_TO_KEYCODE, KeyboardState, MouseState


def test_mouse_starts_at_zero():
    assert MouseState().frame_value() == (0.0, 0.0, 0.0, 0.0)


def test_mouse_press_drag_release_sequence():
    m = MouseState()
    m.move(5, 5)  # motion with the button up changes nothing
    assert m.frame_value() == (0.0, 0.0, 0.0, 0.0)
    m.press(10.7, 20.2)  # whole pixels
    assert m.frame_value() == (10.0, 20.0, 10.0, 20.0)  # w > 0 only on the first frame after the press
    assert m.frame_value() == (10.0, 20.0, 10.0, -20.0)
    m.move(30, 40)
    assert m.frame_value() == (30.0, 40.0, 10.0, -20.0)
    m.release()
    assert m.frame_value() == (30.0, 40.0, -10.0, -20.0)  # xy keep the last drag position
    m.move(99, 99)
    assert m.frame_value() == (30.0, 40.0, -10.0, -20.0)


def test_mouse_press_and_release_within_one_frame_still_signals_the_click():
    m = MouseState()
    m.press(3, 4)
    m.release()
    assert m.frame_value() == (3.0, 4.0, -3.0, 4.0)
    assert m.frame_value() == (3.0, 4.0, -3.0, -4.0)


def test_keyboard_rows_and_auto_repeat():
    k = KeyboardState()
    k.press(65)
    k.press(65)  # auto-repeat is not a press
    assert k.summary() == {"down": [65], "pressed": [65], "toggled": [65]}
    k.end_frame()
    assert k.summary() == {"down": [65], "pressed": [], "toggled": [65]}
    k.release(65)
    k.press(65)
    assert k.summary() == {"down": [65], "pressed": [65], "toggled": []}  # toggles on each press
    data = k.texture_bytes()
    assert len(data) == 768 and data[65] == 255 and data[256 + 65] == 255 and data[512 + 65] == 0


def test_glfw_keys_map_to_javascript_keycodes():
    import glfw

    expect = {glfw.KEY_A: 65, glfw.KEY_Z: 90, glfw.KEY_0: 48, glfw.KEY_9: 57, glfw.KEY_SPACE: 32,
              glfw.KEY_ENTER: 13, glfw.KEY_ESCAPE: 27, glfw.KEY_TAB: 9, glfw.KEY_LEFT: 37, glfw.KEY_UP: 38,
              glfw.KEY_RIGHT: 39, glfw.KEY_DOWN: 40, glfw.KEY_LEFT_SHIFT: 16, glfw.KEY_RIGHT_SHIFT: 16,
              glfw.KEY_LEFT_CONTROL: 17, glfw.KEY_LEFT_ALT: 18, glfw.KEY_F1: 112, glfw.KEY_F12: 123,
              glfw.KEY_BACKSPACE: 8, glfw.KEY_DELETE: 46, glfw.KEY_KP_0: 96, glfw.KEY_SEMICOLON: 186,
              glfw.KEY_COMMA: 188, glfw.KEY_PERIOD: 190, glfw.KEY_SLASH: 191, glfw.KEY_GRAVE_ACCENT: 192}
    for key, code in expect.items():
        assert GLFW_TO_KEYCODE[key] == code, key
    assert all(0 <= c < 256 for c in GLFW_TO_KEYCODE.values())


class FakeTime:
    def __init__(self) -> None:
        self.t = 100.0

    def __call__(self) -> float:
        return self.t


def test_clock_time_delta_pause_resume_reset():
    now = FakeTime()
    clock = Clock(now)
    first = clock.advance()
    assert (first.time, first.delta, first.frame) == (0.0, DEFAULT_DELTA, 0)
    now.t += 0.05
    second = clock.advance()
    assert second.frame == 1 and second.delta == pytest.approx(0.05) and second.time == pytest.approx(0.05)
    clock.pause()
    now.t += 10.0  # paused: iTime frozen
    assert clock.redraw().time == pytest.approx(0.05) and clock.redraw().frame == 1
    clock.resume()
    third = clock.advance()  # first frame after resume uses 1/60
    assert third.delta == DEFAULT_DELTA and third.time == pytest.approx(0.05 + DEFAULT_DELTA) and third.frame == 2
    clock.reset()
    again = clock.advance()
    assert (again.time, again.frame, again.delta) == (0.0, 0, DEFAULT_DELTA)


def test_clock_step_and_seek_while_paused():
    clock = Clock(FakeTime())
    clock.advance()
    clock.pause()
    step = clock.step()
    assert step.frame == 1 and step.time == pytest.approx(DEFAULT_DELTA)
    clock.seek(-5.0)
    assert clock.redraw().time == 0.0 and clock.redraw().frame == 1
    clock.seek(1.0)
    assert clock.redraw().time == 1.0


def test_clock_frame_rate_is_measured_over_about_a_second():
    now = FakeTime()
    clock = Clock(now)
    rates = []
    for _ in range(120):
        rates.append(clock.advance().rate)
        now.t += 0.02
    assert rates[0] == 60.0 and rates[-1] == pytest.approx(50.0)


def test_wrap_time_is_double_precision_modulo():
    import math

    from shadertoy_local.frame import wrap_time

    assert wrap_time(86400.13, 2 * math.pi) == pytest.approx(86400.13 % (2 * math.pi), abs=1e-12)
    assert wrap_time(-1.0, 10.0) == 9.0 and wrap_time(5.0, 10.0) == 5.0 and wrap_time(10.0, 10.0) == 0.0
    for bad in (0.0, -1.0, math.inf, math.nan):
        with pytest.raises(ValueError, match="positive number of seconds"):
            wrap_time(1.0, bad)
