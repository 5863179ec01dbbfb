import json

import numpy as np
import pytest

import pdr
from conftest import FIXTURES, ILC_TRACE


def walking(seconds=20.0, hz=100.0, cadence=2.0):
    t = np.arange(0, seconds, 1 / hz)
    acc = np.column_stack([0.3 * np.sin(np.pi * cadence * t), np.zeros_like(t), 9.81 + 2.5 * np.sin(2 * np.pi * cadence * t)])
    return t, acc


def test_synthetic_walk_has_its_steps():
    t, acc = walking()
    steps = pdr.detect_steps(t, acc)
    # 2 steps a second for 20 s; the walk detector needs ~1 s to start.
    assert 36 <= len(steps) <= 40, len(steps)
    f = steps.frequency_hz[~np.isnan(steps.frequency_hz)]
    assert abs(np.median(f) - 2.0) < 0.05
    assert np.median(steps.acc_range) > 3.0


def test_the_gyroscope_gates_waving():
    # A walking rhythm in |a| throughout; the phone turned about changing axes for the
    # first 20 s (waving), about one axis after (a leg's swing).
    t, acc = walking(seconds=40.0)
    tau = 2 * np.pi
    wave = np.column_stack([4 * np.sin(tau * 0.9 * t), 3.5 * np.cos(tau * 1.3 * t), 3 * np.sin(tau * 1.7 * t)])
    swing = np.column_stack([2.5 * np.sin(tau * 0.9 * t), 0.2 + 0 * t, 0.1 + 0 * t])
    gyro = np.where((t < 20.0)[:, None], wave, swing)
    alone = pdr.detect_steps(t, acc)
    gated = pdr.detect_steps(t, acc, gyro_t=t, gyro=gyro)
    assert (alone.t < 20).sum() > 30
    assert (gated.t < 20).sum() <= 3, gated.t
    # The walk keeps every step once the gate's 2 s window has left the waving.
    assert abs((gated.t >= 22).sum() - (alone.t >= 22).sum()) <= 1
    assert (gated.t >= 20).sum() >= (alone.t >= 20).sum() - 5
    d = pdr.StepDetector()
    got = []
    for ti, a, g in zip(t, acc, gyro):
        d.push_gyro(ti, g)
        got += d.push(ti, a)
    got += d.finish()
    np.testing.assert_array_equal([s.t for s in got], gated.t)
    with pytest.raises(pdr.InvalidArray):
        pdr.detect_steps(t, acc, gyro_t=t)


def test_streaming_equals_batch():
    rec = pdr.read(ILC_TRACE)
    a = rec.streams["accelerometer"]
    batch = pdr.detect_steps(a.t, a.values)
    d = pdr.StepDetector()
    got = []
    for t, v in zip(a.t, a.values):
        got += d.push(t, v)
    got += d.finish()
    assert len(got) == len(batch) > 50
    np.testing.assert_array_equal([s.t for s in got], batch.t)
    np.testing.assert_array_equal([s.acc_range for s in got], batch.acc_range)
    np.testing.assert_array_equal(pdr.detect_steps(rec).t, batch.t)


def test_evaluate_steps_equals_the_cli_json(cli):
    folder = FIXTURES / "oxford-steps"
    want = json.loads(cli("eval", "steps", folder, "--json"))
    got = pdr.evaluate_steps(folder)
    assert got == want
    assert got["summary"]["pooled_f1"] > 0.9
    thesis = pdr.evaluate_steps(folder, settings=pdr.Settings("thesis"))
    assert thesis == json.loads(cli("eval", "steps", folder, "--json", "--step-preset", "thesis"))


def test_fit_steps_equals_the_cli_json_and_its_profile_shortens_the_walk(cli):
    folder = FIXTURES / "ilc" / "site1" / "B1" / "path_data_files"
    want = json.loads(cli("fit-steps", folder, "--height", "1.70", "--json"))
    got = pdr.fit_steps(folder, height_m=1.70)
    assert got.pop("failed") == [] and got.pop("skipped") == []
    assert got.pop("alpha") == 0.5 and "alpha" not in want
    assert got == want
    # The profile as settings: every step shorter by K's ratio to pdr's own.
    s = pdr.Settings(length={"model": got["model"], "k": got["k"]})
    rec = pdr.read(sorted(folder.iterdir())[0])

    def walked(settings):
        shs = pdr.track(rec, settings=settings).shs
        return np.hypot(np.diff(shs.x), np.diff(shs.y)).sum()

    ratio = walked(s) / walked(None)
    assert abs(ratio - got["k"] / pdr.Settings().length.k) < 1e-9, ratio
    # Fitted on the lines between the two traces' waypoints: shorter than pdr's 0.3076.
    assert 0.22 < got["k"] < 0.30 and got["walks"] == 2
    power = pdr.fit_steps(folder, model="power", height_m=1.70)
    assert power["model"] == "power" and 0.0 <= power["alpha"] <= 2.0
    # A recording with neither a distance nor waypoints is skipped, and nothing left raises.
    ox = FIXTURES / "oxford-steps"
    with pytest.raises(pdr.PdrError, match="no walks"):
        pdr.fit_steps(ox, height_m=1.70)
    with pytest.raises(pdr.SettingsError):
        pdr.fit_steps(folder, model="stride")
    with pytest.raises(pdr.PdrError):
        pdr.fit_steps(folder, height_m=-1.0)


def test_detector_settings_are_checked():
    with pytest.raises(pdr.SettingsError):
        pdr.StepDetector(pdr.Settings(steps={"walk_std": -1.0}))
