"""Pilot-input sources: joystick mapping (fake device + real pygame events), keyboard, network."""

import math
import os
import socket
import struct
import time

import numpy as np
import pytest

# pygame must find the dummy drivers before it initialises (no window, no sound)
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

from helidyn.io import pilot_json as pj  # noqa: E402
from helidyn.realtime.pilots import (  # noqa: E402
    BUILTIN_MAPPINGS,
    CONTROL_NAMES,
    FlightGearPilot,
    GamepadDevice,
    JoystickMapping,
    JoystickPilot,
    JsonPilot,
    KeyboardPilot,
    MappingError,
    PilotDeviceError,
    PilotSource,
    builtin_mapping,
    control_travel,
    lever_axis,
    load_joystick_mapping,
    mapping_for_device,
    resolve_mapping,
    shape_axis,
)
from helidyn.realtime.pilots.builtin import builtin_text, choose_mapping, devices  # noqa: E402

TRAVEL = np.array([(-5.0, 5.0), (0.0, 9.0), (-5.0, 5.0), (-3.0, 3.0), (0.0, 1.0)])  # AH-1G file values
TRIM = np.array([1.4273587875391935, 3.127120583933237, -1.2191771709649797, -0.5776726796456307, 1.0])


def within_travel(u):
    return u.shape == (5,) and np.all(np.isfinite(u)) and np.all(u >= TRAVEL[:, 0]) and np.all(u <= TRAVEL[:, 1])


@pytest.fixture
def pg():
    pygame = pytest.importorskip("pygame")
    pygame.display.init()
    pygame.event.clear()
    yield pygame
    pygame.event.clear()


def test_travel_comes_from_the_aircraft():
    assert np.array_equal(control_travel(), TRAVEL)
    with pytest.raises(ValueError):
        control_travel([[0, 1]] * 4)
    with pytest.raises(ValueError, match="outside its travel"):
        PilotSource(initial=[0.0, 10.0, 0.0, 0.0, 1.0])
    with pytest.raises(ValueError):
        PilotSource(initial=[0.0, 1.0, np.nan, 0.0, 1.0])


# ------------------------------------------------------------------ axis shaping


def test_shape_axis_dead_zone_expo_invert():
    assert shape_axis(0.04, dead_zone=0.05) == 0.0
    assert shape_axis(-0.05, dead_zone=0.05) == 0.0
    # continuous at the edge of the dead zone and still full at full deflection
    assert shape_axis(0.0500001, dead_zone=0.05) == pytest.approx(0.0, abs=1e-6)
    assert shape_axis(1.0, dead_zone=0.05) == 1.0 and shape_axis(-1.0, dead_zone=0.2, expo=0.7) == -1.0
    assert shape_axis(0.525, dead_zone=0.05) == pytest.approx(0.5)
    assert shape_axis(0.5, expo=1.0) == pytest.approx(0.125)
    assert shape_axis(0.5, expo=0.4) == pytest.approx(0.6 * 0.5 + 0.4 * 0.125)
    assert shape_axis(0.3, invert=True) == pytest.approx(-0.3)
    assert shape_axis(-32768 / 32767) == -1.0  # SDL's end value is clamped
    assert lever_axis(-1.0) == 0.0 and lever_axis(1.0) == 1.0 and lever_axis(0.0) == 0.5
    assert lever_axis(-0.97, dead_zone=0.02) == 0.0  # the band at the end reads full down
    assert lever_axis(0.5, invert=True) == pytest.approx(0.25)


# ------------------------------------------------------------------ mapping file

GOOD = """
[device]
index = 0

[axes.lon]
axis = 1
dead_zone = 0.05
expo = 0.2

[axes.lat]
axis = 0

[axes.ped]
axis = 3
scale = 0.5

[axes.col]
axis = 2
invert = true
dead_zone = 0.02

[buttons]
cyclic_trim = 0
throttle_toggle = 1
trim_reset = 2

[trim]
recentre = 0.15
"""


def test_load_good_mapping(tmp_path):
    f = tmp_path / "stick.toml"
    f.write_text(GOOD)
    m = load_joystick_mapping(f)
    assert set(m.axes) == {"lon", "lat", "ped", "col"}
    assert m.axes["lon"].axis == 1 and m.axes["lon"].dead_zone == 0.05 and m.axes["lon"].expo == 0.2
    assert m.axes["col"].invert and m.axes["ped"].scale == 0.5
    assert (m.cyclic_trim_button, m.throttle_toggle_button, m.trim_reset_button) == (0, 1, 2)
    assert m.trim_recentre == 0.15 and m.device_index == 0 and m.source == str(f)


@pytest.mark.parametrize(
    "text, key, message",
    [
        ("[axes.collective]\naxis = 1", "axes.collective", "unknown control 'collective'"),
        ("[axes.lon]\naxis = 1.5", "axes.lon.axis", "not an integer"),
        ('[axes.lon]\naxis = "1"', "axes.lon.axis", "not an integer"),
        ("[axes.lon]\naxis = true", "axes.lon.axis", "not an integer"),
        ("[axes.lon]\naxis = -1", "axes.lon.axis", ">= 0"),
        ("[axes.lon]\naxis = 1\ndead_zone = 1.0", "axes.lon.dead_zone", "outside [0, 1)"),
        ("[axes.lon]\naxis = 1\ndead_zone = -0.1", "axes.lon.dead_zone", "outside [0, 1)"),
        ("[axes.col]\naxis = 1\ndead_zone = 0.5", "axes.col.dead_zone", "outside [0, 0.5)"),
        ("[axes.lon]\naxis = 1\nexpo = 1.5", "axes.lon.expo", "outside [0, 1]"),
        ("[axes.lon]\naxis = 1\nscale = 0", "axes.lon.scale", "outside (0, 1]"),
        ("[axes.col]\naxis = 1\nexpo = 0.3", "axes.col.expo", "centred axes"),
        ("[axes.lon]\naxis = 1\ndeadzone = 0.1", "axes.lon.deadzone", "unknown key"),
        ("[axes.lon]\ninvert = true", "axes.lon.axis", "missing"),
        ("[axes.lon]\naxis = 1\ninvert = 1", "axes.lon.invert", "true or false"),
        ("[axes.lon]\naxis = 1\n[axes.lat]\naxis = 1", "axes.lat.axis", "already mapped to 'lon'"),
        ("[buttons]\ncyclic_trim = 2.0", "buttons.cyclic_trim", "not an integer"),
        ("[buttons]\nfire = 2", "buttons.fire", "unknown button function"),
        ("[buttons]\ncyclic_trim = 2\nthrottle_toggle = 2", "buttons.throttle_toggle", "already used"),
        ("[axes.throttle]\naxis = 4\n[buttons]\nthrottle_toggle = 1", "buttons.throttle_toggle", "one or the other"),
        ("[stick]\nx = 1", "stick", "unknown section"),
        ("[trim]\nrecentre = 1.0", "trim.recentre", "outside (0, 1)"),
        ("[axes.lon\naxis = 1", "(syntax)", "not valid TOML"),
        ('[device]\nlayout = "xbox"', "device.layout", "not one of joystick, gamepad"),
    ],
)
def test_bad_mapping_errors_name_file_key_and_problem(tmp_path, text, key, message):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(MappingError) as ei:
        load_joystick_mapping(f)
    err = ei.value
    assert isinstance(err, ValueError)
    assert err.key == key and message in str(err) and str(f) in str(err)


def test_missing_mapping_file(tmp_path):
    with pytest.raises(MappingError, match="cannot read"):
        load_joystick_mapping(tmp_path / "nope.toml")


# ------------------------------------------------------------------ joystick


class FakeJoystick:
    """The part of pygame.joystick.Joystick the pilot uses."""

    def __init__(self, n_axes=5, n_buttons=4, instance_id=7):
        self.axes = [0.0] * n_axes
        self.n_buttons = n_buttons
        self.instance_id = instance_id

    def get_axis(self, i):
        v = self.axes[i]
        if isinstance(v, Exception):
            raise v
        return v

    def get_numaxes(self):
        return len(self.axes)

    def get_numbuttons(self):
        return self.n_buttons

    def get_instance_id(self):
        return self.instance_id

    def get_name(self):
        return "Fake HOTAS"


PLAIN = {
    "axes": {"lon": {"axis": 1}, "lat": {"axis": 0}, "ped": {"axis": 3}, "col": {"axis": 2, "invert": True}},
    "buttons": {"cyclic_trim": 0, "throttle_toggle": 1, "trim_reset": 2},
}


def press(pygame, button, instance_id=7):
    pygame.event.post(pygame.event.Event(pygame.JOYBUTTONDOWN, instance_id=instance_id, button=button))


def test_joystick_axes_scale_to_travel(pg):
    js = FakeJoystick()
    pilot = JoystickPilot(PLAIN, joystick=js)
    js.axes = [1.0, 1.0, -1.0, -1.0, 0.0]  # right, aft, lever forward (inverted -> up), left pedal
    assert np.array_equal(pilot(), [5.0, 9.0, 5.0, -3.0, 1.0])
    js.axes = [-0.4, 0.5, 0.0, 0.5, 0.0]
    assert pilot() == pytest.approx([2.5, 4.5, -2.0, 1.5, 1.0])
    js.axes = [0.0, -1.0, 1.0, 0.0, 0.0]
    assert pilot() == pytest.approx([-5.0, 0.0, 0.0, 0.0, 1.0])


def test_joystick_centre_is_the_trim_and_full_deflection_reaches_the_stops(pg):
    js = FakeJoystick()
    pilot = JoystickPilot(PLAIN, joystick=js, initial=TRIM)
    js.axes = [0.0, 0.0, -1.0 + 2 * (1 - TRIM[1] / 9.0), 0.0, 0.0]  # lever at the trim collective
    assert pilot() == pytest.approx(TRIM)
    js.axes = [1.0, 1.0, 0.0, 1.0, 0.0]
    u = pilot()
    assert (u[0], u[2], u[3]) == (5.0, 5.0, 3.0)
    js.axes = [-1.0, -1.0, 0.0, -1.0, 0.0]
    u = pilot()
    assert (u[0], u[2], u[3]) == (-5.0, -5.0, -3.0)
    js.axes = [0.0, 0.5, 0.0, 0.0, 0.0]
    assert pilot()[0] == pytest.approx(TRIM[0] + 0.5 * (5.0 - TRIM[0]))


def test_joystick_dead_zone_expo_scale_applied(pg):
    js = FakeJoystick()
    m = {"axes": {"lon": {"axis": 1, "dead_zone": 0.1, "expo": 0.5}, "ped": {"axis": 3, "scale": 0.5}}}
    pilot = JoystickPilot(m, joystick=js)
    js.axes = [0.0, 0.08, 0.0, 1.0, 0.0]
    u = pilot()
    assert u[0] == 0.0 and u[3] == 1.5
    js.axes[1] = 0.55  # (0.55 - 0.1) / 0.9 = 0.5 -> 0.5 * 0.5 + 0.5 * 0.125
    assert pilot()[0] == pytest.approx(5.0 * 0.3125)


def test_cyclic_trim_button_holds_then_follows_from_new_centre(pg):
    js = FakeJoystick()
    pilot = JoystickPilot(PLAIN, joystick=js)
    js.axes = [-0.2, 0.4, 0.0, 0.0, 0.0]
    u = pilot()
    assert (u[0], u[2]) == pytest.approx((2.0, -1.0))
    press(pg, 0)
    assert pilot()[[0, 2]] == pytest.approx([2.0, -1.0])  # trimmed where the stick was
    js.axes[1] = 0.3  # spring brings the stick back...
    assert pilot()[[0, 2]] == pytest.approx([2.0, -1.0])  # ...output held, no jump
    js.axes[0], js.axes[1] = 0.0, 0.05  # back within recentre (0.1)
    assert pilot()[0] == pytest.approx(2.0 + 0.05 * (5.0 - 2.0))
    js.axes[1] = 0.0
    assert pilot()[[0, 2]] == pytest.approx([2.0, -1.0])  # released stick flies the trim
    js.axes[1] = -1.0
    assert pilot()[0] == -5.0  # full authority kept
    press(pg, 0, instance_id=99)  # another device's button: ignored
    js.axes[1] = 0.0
    assert pilot()[0] == pytest.approx(2.0) and pilot.n_trims == 1
    press(pg, 2)  # trim reset
    assert pilot()[[0, 2]] == pytest.approx([0.0, 0.0])


def test_throttle_toggle_button(pg):
    js = FakeJoystick()
    pilot = JoystickPilot(PLAIN, joystick=js)
    assert pilot()[4] == 1.0
    press(pg, 1)
    assert pilot()[4] == 0.0
    press(pg, 1)
    press(pg, 1)
    press(pg, 1)  # three presses within one frame: none is lost
    assert pilot()[4] == 1.0 and pilot.n_throttle_toggles == 4


def test_joystick_malformed_axis_is_held_and_counted(pg):
    js = FakeJoystick()
    pilot = JoystickPilot(PLAIN, joystick=js)
    js.axes[1] = 0.5
    assert pilot()[0] == 2.5
    js.axes[1] = float("nan")
    assert pilot()[0] == 2.5 and pilot.n_malformed == 1
    js.axes[1] = pg.error("Joystick not initialized")
    assert pilot()[0] == 2.5 and pilot.n_malformed == 2
    js.axes[1] = "junk"
    assert pilot()[0] == 2.5 and pilot.n_malformed == 3


def test_joystick_output_always_within_travel(pg):
    rng = np.random.default_rng(1)
    js = FakeJoystick()
    pilot = JoystickPilot(PLAIN, joystick=js, initial=TRIM)
    for i in range(300):
        js.axes = list(rng.uniform(-1.2, 1.2, 5))
        if i % 50 == 0:
            press(pg, 0)
        assert within_travel(pilot())


def test_joystick_unplugged_holds_controls(pg):
    js = FakeJoystick()
    pilot = JoystickPilot(PLAIN, joystick=js)
    js.axes[1] = 0.5
    pilot()
    pg.event.post(pg.event.Event(pg.JOYDEVICEREMOVED, instance_id=7))
    js.axes[1] = RuntimeError("gone")
    assert pilot()[0] == 2.5 and not pilot.connected and pilot.disconnects == 1
    assert pilot.n_malformed == 0  # not polled while disconnected


def test_mapping_checked_against_the_device(pg):
    with pytest.raises(MappingError, match="has 2 axes"):
        JoystickPilot(PLAIN, joystick=FakeJoystick(n_axes=2))
    with pytest.raises(MappingError, match="has 2 buttons"):
        JoystickPilot(PLAIN, joystick=FakeJoystick(n_buttons=2))


def test_no_joystick_is_a_clear_error(pg):
    pg.joystick.init()
    if pg.joystick.get_count():
        pytest.skip("a real joystick is attached")
    with pytest.raises(PilotDeviceError, match="no joystick found"):
        JoystickPilot(JoystickMapping.from_dict(PLAIN))
    with pytest.raises(PilotDeviceError, match="no joystick found.*--input keyboard"):
        JoystickPilot()  # no mapping: the built-in one for the device, but there is none


# ------------------------------------------------------------------ built-in mappings (SDL virtual devices)

# (device name, axes, buttons, hats, game controller) -> the built-in mapping chosen
DEVICES = [
    (("Logitech Extreme 3D Pro", 4, 12, 1, False), "logitech_extreme_3d_pro"),
    (("Logitech Logitech Extreme 3D", 4, 12, 1, False), "logitech_extreme_3d_pro"),  # as Linux names it
    (("Thrustmaster T.Flight Hotas X", 5, 12, 1, False), "thrustmaster_tflight_hotas"),
    (("Thrustmaster T.Flight Hotas 4", 5, 14, 1, False), "thrustmaster_tflight_hotas"),
    (("Thrustmaster T.16000M", 4, 16, 1, False), "thrustmaster_t16000m"),
    (("Xbox Series X Controller", 6, 15, 0, True), "gamepad"),
    (("Cheap USB Joystick", 4, 8, 0, False), "generic_stick"),
]


@pytest.fixture
def virtual():
    """Attach SDL virtual joysticks; every one is detached at the end."""
    from sdl_virtual import VirtualJoystick, sdl_pygame

    pygame = sdl_pygame()
    pygame.event.clear()
    if pygame.joystick.get_count():
        pytest.skip("a real joystick is attached")
    made = []

    def attach(name, n_axes=4, n_buttons=12, n_hats=0, gamepad=False):
        made.append(VirtualJoystick(pygame, name, n_axes, n_buttons, n_hats, gamepad))
        return made[-1]

    yield attach
    for v in reversed(made):
        v.detach()
    pygame.event.clear()


def test_every_builtin_mapping_is_valid_and_fits_its_device():
    assert set(BUILTIN_MAPPINGS) == {key for _, key in DEVICES}
    for (name, n_axes, n_buttons, _, gamepad), key in DEVICES:
        assert choose_mapping(name, n_axes, gamepad) == key, name
        m = builtin_mapping(key)
        assert m.source == f"built-in mapping {key!r}" and m.device_index == 0
        assert set(m.axes) == {"lon", "lat", "col", "ped"}, key  # a helicopter needs all four
        assert m.layout == ("gamepad" if key == "gamepad" else "joystick")
        n_ax = 6 if gamepad else n_axes
        assert max(a.axis for a in m.axes.values()) < n_ax
        assert not m.axes["col"].expo and all(a.dead_zone > 0 for a in m.axes.values())
        assert m.cyclic_trim_button is not None and m.cyclic_trim_button < n_buttons
        assert "[axes.lon]" in builtin_text(key)
    assert choose_mapping("Some Wheel", 3, False) is None  # too few axes for a helicopter
    with pytest.raises(MappingError, match="no built-in mapping of that name"):
        builtin_text("joystick")


def test_resolve_mapping_takes_a_file_before_a_builtin_name(tmp_path, monkeypatch):
    assert resolve_mapping("gamepad").source == "built-in mapping 'gamepad'"
    monkeypatch.chdir(tmp_path)
    (tmp_path / "gamepad").write_text(GOOD)
    assert resolve_mapping("gamepad").source == "gamepad"
    with pytest.raises(MappingError, match="cannot read"):
        resolve_mapping("gamepad.toml")


@pytest.mark.parametrize("device, key", DEVICES, ids=[d[0][0] for d in DEVICES])
def test_default_mapping_chosen_by_the_device_and_flown(virtual, device, key):
    name, n_axes, n_buttons, n_hats, gamepad = device
    v = virtual(name, n_axes, n_buttons, n_hats, gamepad)
    [info] = devices()
    assert (info.name, info.n_axes, info.n_buttons, info.gamepad) == (name, n_axes, n_buttons, gamepad)
    pilot = JoystickPilot(initial=TRIM)  # no mapping
    m = pilot.mapping
    assert m.source == f"built-in mapping {key!r} for {name!r} (device 0)"
    assert isinstance(pilot.joystick, GamepadDevice) == gamepad
    assert pilot()[[0, 2, 3]] == pytest.approx(TRIM[[0, 2, 3]])  # centred stick: the trim
    # full aft stick, full right, full right pedal, lever fully forward (pad: stick up): the stops
    v.axis(m.axes["lon"].axis, 1.0)
    v.axis(m.axes["lat"].axis, 1.0)
    v.axis(m.axes["ped"].axis, 1.0)
    v.axis(m.axes["col"].axis, -1.0)
    # (pygame reads SDL's 32767 as 32767/32768: a hair short of the stop)
    assert pilot() == pytest.approx([5.0, 9.0, 5.0, 3.0, 1.0], abs=1e-3)
    v.axis(m.axes["col"].axis, 1.0)
    assert pilot()[1] == 0.0  # lever back: collective down
    # a press of the trim button, through SDL's own events, holds the cyclic there
    v.press(m.cyclic_trim_button)
    v.axis(m.axes["lon"].axis, 0.0)
    v.axis(m.axes["lat"].axis, 0.0)
    assert pilot()[[0, 2]] == pytest.approx([5.0, 5.0], abs=1e-3) and pilot.n_trims == 1
    if m.throttle_toggle_button is not None:
        v.press(m.throttle_toggle_button)
        assert pilot()[4] == 0.0 and pilot.n_throttle_toggles == 1
    pilot.close()


def test_named_stick_preferred_to_a_pad_and_an_unknown_device(virtual):
    virtual("Cheap USB Joystick", 4, 8)
    virtual("Xbox Series X Controller", 6, 15, gamepad=True)
    virtual("Logitech Extreme 3D Pro", 4, 12, 1)
    m, dev = mapping_for_device()
    assert (dev.index, dev.name) == (2, "Logitech Extreme 3D Pro") and m.device_index == 2
    assert m.source.startswith("built-in mapping 'logitech_extreme_3d_pro'")


def test_no_builtin_mapping_fits_a_two_axis_device(virtual):
    virtual("Rudder Pedals", 3, 0)
    with pytest.raises(PilotDeviceError, match="no built-in mapping fits.*'Rudder Pedals' with 3 axes.*--mapping FILE"):
        JoystickPilot()


def test_gamepad_layout_on_a_plain_joystick_is_a_clear_error(virtual):
    virtual("Cheap USB Joystick", 4, 8)
    with pytest.raises(PilotDeviceError, match="does not know 'Cheap USB Joystick' as a game controller"):
        JoystickPilot(builtin_mapping("gamepad"))


# ------------------------------------------------------------------ keyboard


def key(pygame, k, down=True):
    pygame.event.post(pygame.event.Event(pygame.KEYDOWN if down else pygame.KEYUP, key=k))


def frames(pilot, t0, n, dt=0.01):
    u = None
    for i in range(1, n + 1):
        u = pilot(t0 + i * dt)
    return u


def test_keyboard_rate_limited_motion_and_centring(pg):
    kb = KeyboardPilot()
    kb(0.0)
    key(pg, pg.K_UP)  # stick forward: lon decreases at 2.5 in/s
    u = frames(kb, 0.0, 50)
    assert u[0] == pytest.approx(-1.25)
    key(pg, pg.K_UP, down=False)  # released: springs back at 5 in/s
    u = frames(kb, 0.5, 10)
    assert u[0] == pytest.approx(-0.75)
    u = frames(kb, 0.6, 30)
    assert u[0] == 0.0  # reaches the centre exactly, no overshoot
    key(pg, pg.K_RIGHT)
    key(pg, pg.K_d)
    u = frames(kb, 0.9, 20)
    assert u[2] == pytest.approx(0.5) and u[3] == pytest.approx(0.3)  # 2.5 and 1.5 in/s


def test_keyboard_collective_holds_and_clamps(pg):
    kb = KeyboardPilot()
    kb(0.0)
    key(pg, pg.K_w)
    u = frames(kb, 0.0, 100)  # 2.25 in/s for 1 s
    assert u[1] == pytest.approx(2.25)
    key(pg, pg.K_w, down=False)
    u = frames(kb, 1.0, 100)
    assert u[1] == pytest.approx(2.25)  # a lever stays where it is left
    key(pg, pg.K_w)
    u = frames(kb, 2.0, 500)
    assert u[1] == 9.0 and within_travel(u)  # stops at full up
    assert kb.n_malformed == 0


def test_keyboard_centre_is_initial_and_trim_key_moves_it(pg):
    kb = KeyboardPilot(initial=TRIM)
    assert kb(0.0) == pytest.approx(TRIM)
    key(pg, pg.K_DOWN)
    u = frames(kb, 0.0, 20)
    assert u[0] == pytest.approx(TRIM[0] + 0.5)
    key(pg, pg.K_DOWN, down=False)
    key(pg, pg.K_t)
    u = frames(kb, 0.2, 50)
    assert u[0] == pytest.approx(TRIM[0] + 0.5)  # trimmed: no centring back


def test_keyboard_tap_within_one_frame_moves_and_focus_loss_releases(pg):
    kb = KeyboardPilot()
    kb(0.0)
    key(pg, pg.K_LEFT)
    key(pg, pg.K_LEFT, down=False)
    assert kb(0.01)[2] == pytest.approx(-0.025)
    key(pg, pg.K_a)
    frames(kb, 0.01, 10)
    pg.event.post(pg.event.Event(pg.WINDOWFOCUSLOST))
    before = kb.controls[3]
    after = frames(kb, 0.11, 10)[3]
    assert before < 0 and after > before  # pedal no longer held: it centres


def test_keyboard_frozen_when_time_stands_still_and_reset_safe(pg):
    kb = KeyboardPilot()
    kb(1.0)
    key(pg, pg.K_UP)
    assert kb(1.0)[0] == 0.0  # paused simulation: t does not advance
    assert kb(1.5)[0] == pytest.approx(-0.25)  # one frame is limited to max_dt = 0.1 s
    assert kb(0.0)[0] == pytest.approx(-0.25)  # time went back (reset): no motion


def test_keyboard_configuration_errors(pg):
    with pytest.raises(ValueError, match="unknown key function"):
        KeyboardPilot(keys={"fire": 32})
    with pytest.raises(ValueError, match="two functions"):
        KeyboardPilot(keys={"cyclic_trim": pg.K_UP})
    with pytest.raises(ValueError):
        KeyboardPilot(rate=0.0)


# ------------------------------------------------------------------ network


def ctrls_packet(aileron=0.0, elevator=0.0, rudder=0.0, throttle0=0.0, trims=(0.0, 0.0, 0.0), version=27):
    """FGNetCtrls v27 by its documented byte offsets (ecosystem reference, section 1.5)."""
    buf = bytearray(744)
    struct.pack_into(">I", buf, 0, version)
    struct.pack_into(">3d", buf, 8, aileron, elevator, rudder)
    struct.pack_into(">3d", buf, 32, *trims)
    struct.pack_into(">d", buf, 160, throttle0)
    return bytes(buf)


@pytest.fixture
def udp():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    yield s
    s.close()


def deliver(pilot, sock, packets, until):
    for p in packets:
        sock.sendto(p, ("127.0.0.1", pilot.port))
    deadline = time.monotonic() + 2.0
    while time.monotonic() < deadline:
        u = pilot()
        if until(pilot, u):
            return u
        time.sleep(0.002)
    raise AssertionError("loopback packets did not arrive")


def test_flightgear_mapping_signs_and_scaling(udp):
    with FlightGearPilot(port=0, initial=TRIM) as pilot:
        assert pilot() == pytest.approx(TRIM)  # nothing received yet
        u = deliver(
            pilot,
            udp,
            [ctrls_packet(aileron=-0.4, elevator=0.5, rudder=0.5, throttle0=0.25)],
            lambda p, u: p.receiver.n_valid == 1,
        )
        # elevator +0.5 is stick *forward* in FlightGear: lon = -2.5 in (aft positive)
        assert u == pytest.approx([-2.5, 2.25, -2.0, 1.5, 1.0])
        u = deliver(
            pilot,
            udp,
            [ctrls_packet(elevator=-0.5, trims=(0.1, -0.25, -0.5), throttle0=1.0)],
            lambda p, u: p.receiver.n_valid == 2,
        )
        assert u == pytest.approx([3.75, 9.0, 0.5, -1.5, 1.0])  # trims added before scaling
        assert pilot.n_clamped == 0


def test_flightgear_out_of_range_clamped_malformed_counted(udp):
    with FlightGearPilot(port=0) as pilot:
        u = deliver(
            pilot,
            udp,
            [ctrls_packet(aileron=3.0, elevator=-7.0, rudder=-2.0, throttle0=1.5)],
            lambda p, u: p.receiver.n_valid == 1,
        )
        assert np.array_equal(u, [5.0, 9.0, 5.0, -3.0, 1.0]) and pilot.n_clamped == 4
        bad = [
            b"\x00" * 100,
            ctrls_packet(version=26),
            ctrls_packet(aileron=float("nan")),
            pj.encode_pilot_json(0, 0, 0, 0),
        ]
        u2 = deliver(pilot, udp, bad, lambda p, u: p.n_malformed == 4)
        assert np.array_equal(u2, u) and within_travel(u2)
        assert pilot.receiver.errors == {"size": 2, "version": 1, "value": 1}
        assert pilot.rejected == {"wrong_size": 2, "wrong_version": 1, "non_finite": 1}  # the loop's words


def test_json_pilot_clamps_counts_and_keeps_throttle(udp):
    with JsonPilot(port=0, initial=TRIM) as pilot:
        u = deliver(pilot, udp, [pj.encode_pilot_json(1.0, 4.0, -0.5, 0.25)], lambda p, u: p.receiver.n_valid == 1)
        assert np.array_equal(u, [1.0, 4.0, -0.5, 0.25, 1.0])  # throttle kept at 1
        u = deliver(
            pilot, udp, [pj.encode_pilot_json(99.0, -3.0, 0.0, 0.0, throttle=0)], lambda p, u: p.receiver.n_valid == 2
        )
        assert np.array_equal(u, [5.0, 0.0, 0.0, 0.0, 0.0]) and pilot.n_clamped == 1
        bad = [
            b"{not json",
            b'{"lon": 1, "col": 2, "lat": 3}',
            b'{"lon": NaN, "col": 2, "lat": 3, "ped": 0}',
            b'{"lon": "1", "col": 2, "lat": 3, "ped": 0}',
            b"\xff\xfe",
            b"[1, 2, 3, 4]",
        ]
        u2 = deliver(pilot, udp, bad, lambda p, u: p.n_malformed == len(bad))
        assert np.array_equal(u2, u)
        kinds = ("bad_json", "missing_key", "non_finite", "non_numeric", "bad_encoding", "not_object")
        assert pilot.rejected == dict.fromkeys(kinds, 1)


def test_every_source_returns_a_fresh_full_vector(udp):
    with JsonPilot(port=0) as pilot:
        a = pilot()
        a[0] = 123.0  # the caller may scribble on it
        b = pilot(0.0, np.zeros(23))
        assert b.shape == (5,) and b[0] == 0.0 and within_travel(b)
        assert tuple(CONTROL_NAMES) == ("lon", "col", "lat", "ped", "throttle")
        assert not math.isnan(b.sum())
