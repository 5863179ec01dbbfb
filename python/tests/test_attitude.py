import json
import threading
import time

import numpy as np
import pytest

import pdr
from conftest import NEXUS5


def merged(rec):
    """Every gyroscope, accelerometer and magnetometer sample in time order (ties in that
    order, as the batch filter takes them)."""
    items = []
    for order, kind in enumerate(("gyroscope", "accelerometer", "magnetometer")):
        s = rec.streams[kind]
        items += [(t, order, v) for t, v in zip(s.t, s.values)]
    items.sort(key=lambda x: (x[0], x[1]))
    return items


def test_recording_attitude_equals_the_cli_csv(cli, tmp_path):
    out = tmp_path / "att.csv"
    cli("attitude", NEXUS5, "-o", out)
    rows = out.read_text().splitlines()
    assert rows[0] == "t,qw,qx,qy,qz"
    att = pdr.attitude(pdr.read(NEXUS5))
    # Smoothed backward (the default), the first 0.46 s too, before the forward filter starts.
    assert len(att) == len(rows) - 1 == 7859
    # Formatted as the CLI formats them: every digit the CSV has is the same.
    mine = [f"{t:.5f},{q[0]:.6f},{q[1]:.6f},{q[2]:.6f},{q[3]:.6f}" for t, q in zip(att.t, att.q)]
    assert mine == rows[1:]
    csv = np.loadtxt(out, delimiter=",", skiprows=1)
    assert np.max(np.abs(csv[:, 1:] - att.q)) <= 5e-7 + 1e-9


def test_streaming_equals_batch_and_the_recording_path():
    rec = pdr.read(NEXUS5)
    g, a, m = (rec.streams[k] for k in ("gyroscope", "accelerometer", "magnetometer"))
    # The streaming filter runs forward only: so does the batch one without smoothing.
    forward = pdr.Settings(attitude={"smooth_heading": False})
    batch = pdr.estimate_attitude(
        g.t, g.values, a.values, m.values, t_acc=a.t, t_mag=m.t, settings=forward
    )
    smoothed = pdr.estimate_attitude(g.t, g.values, a.values, m.values, t_acc=a.t, t_mag=m.t)
    assert not np.isnan(smoothed).any() and np.isnan(batch[:, 0]).sum() == 46
    assert batch.shape == (len(g), 4)
    f = pdr.AttitudeFilter()
    stream = np.full_like(batch, np.nan)
    k = 0
    gated = 0
    for t, order, v in merged(rec):
        if order == 0:
            f.update_gyro(t, v)
            if f.quaternion is not None:
                stream[k] = f.quaternion
            k += 1
        elif order == 1:
            gated += not f.update_accel(t, v)
        else:
            f.update_mag(t, v)
    assert k == len(g)
    np.testing.assert_array_equal(np.isnan(stream), np.isnan(batch))
    ok = ~np.isnan(batch[:, 0])
    assert np.max(np.abs(stream[ok] - batch[ok])) <= 1e-12
    # The recording path (the platform's streams, as `pdr attitude`) gives the same states.
    att = pdr.attitude(rec, forward)
    np.testing.assert_array_equal(att.q, batch[ok])
    np.testing.assert_array_equal(pdr.attitude(rec).q, smoothed)
    s = f.stats()
    assert s["acc_gated"] == 12 and s["acc_updates"] == 7801
    assert gated >= s["acc_gated"]


def test_flags_and_accuracy_on_a_still_phone():
    # Flat on a table, screen up, y to magnetic north: the attitude is the identity.
    f = pdr.AttitudeFilter()
    assert f.initialising and f.quaternion is None
    field = [0.0, 20.0, -40.0]  # µT: north and down
    for i in range(300):
        t = i * 0.01
        f.update_gyro(t, [0, 0, 0])
        f.update_accel(t, [0, 0, 9.81])
        f.update_mag(t, field)
    q = f.quaternion
    assert not f.initialising
    assert abs(abs(q[0]) - 1) < 1e-6
    assert not f.update_accel(3.0, [0, 0, 40.0]) and f.accel_gated
    assert f.update_accel(3.0, [0, 0, 9.81]) and not f.accel_gated
    with pytest.raises(pdr.InvalidArray, match="backwards"):
        f.update_gyro(1.0, [0, 0, 0])
    with pytest.raises(pdr.InvalidArray, match="finite"):
        f.update_mag(3.1, [np.nan, 0, 0])
    with pytest.raises(pdr.InvalidArray, match="beyond any sensor"):
        f.update_gyro(3.1, [1e308, 0, 0])
    with pytest.raises(pdr.InvalidArray, match="3 values"):
        f.update_accel(3.1, [0, 9.81])


def test_estimate_attitude_rejects_bad_arrays():
    t = np.arange(0, 1, 0.01)
    z = np.zeros((len(t), 3))
    with pytest.raises(pdr.InvalidArray, match="shape"):
        pdr.estimate_attitude(t, z[:, :2], z, z)
    with pytest.raises(pdr.InvalidArray, match="backwards"):
        pdr.estimate_attitude(t[::-1], z, z, z)


def test_long_calls_release_the_gil():
    rec = pdr.read(NEXUS5)
    g, a, m = (rec.streams[k] for k in ("gyroscope", "accelerometer", "magnetometer"))
    reps = 40
    tg = np.concatenate([g.t + i * 1000 for i in range(reps)])
    ta = np.concatenate([a.t + i * 1000 for i in range(reps)])
    tm = np.concatenate([m.t + i * 1000 for i in range(reps)])
    args = (tg, np.tile(g.values, (reps, 1)), np.tile(a.values, (reps, 1)), np.tile(m.values, (reps, 1)))
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    th = threading.Thread(target=count)
    th.start()
    time.sleep(0.01)
    t0 = time.perf_counter()
    pdr.estimate_attitude(*args, t_acc=ta, t_mag=tm)
    t1 = time.perf_counter()
    stop.set()
    th.join()
    during = [x for x in ticks if t0 < x < t1]
    # The other thread ran while the filter did (it could not if the GIL were held).
    assert t1 - t0 > 0.02 and len(during) >= 5, (t1 - t0, len(during))


def test_attitude_error_scores_as_the_cli(cli):
    rec = pdr.read(NEXUS5)
    att = pdr.attitude(rec)
    mine = pdr.attitude_error(rec, att.t, att.q)
    want = json.loads(cli("eval", "attitude", NEXUS5, "--json"))["recordings"][0]["pdr"]
    assert mine == want
    assert mine["angle_deg"]["mean"] < 8.0
    # A frozen estimate (the first state throughout) is far worse.
    frozen = pdr.attitude_error(rec, att.t, np.tile(att.q[0], (len(att.t), 1)))
    assert frozen["angle_deg"]["mean"] > 3 * mine["angle_deg"]["mean"]


def test_six_axis_without_a_magnetometer_keeps_the_tilt_and_turns_relative():
    rec = pdr.read(NEXUS5)
    g, a, m = (rec.streams[k] for k in ("gyroscope", "accelerometer", "magnetometer"))
    nine = pdr.estimate_attitude(g.t, g.values, a.values, m.values, t_acc=a.t, t_mag=m.t)
    six = pdr.estimate_attitude(g.t, g.values, a.values, t_acc=a.t)
    ok = ~np.isnan(nine[:, 0]) & ~np.isnan(six[:, 0])
    assert ok.sum() > 0.9 * len(g)

    def up_in_body(q):
        # The third row of R(q): earth Up in body coordinates.
        w, x, y, z = q.T
        return np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], 1)

    # The same tilt to a few degrees (the heading alone differs).
    cos = np.sum(up_in_body(nine[ok]) * up_in_body(six[ok]), 1)
    tilt = np.degrees(np.arccos(np.clip(cos, -1, 1)))
    assert np.median(tilt) < 2.0, np.median(tilt)
    # The streaming filter says it is six-axis.
    f = pdr.AttitudeFilter()
    f.six_axis()
    for t, v, w in zip(a.t[:200], a.values[:200], g.values[:200]):
        f.update_gyro(t, w)
        f.update_accel(t, v)
    assert f.quaternion is not None
    assert f.stats()["relative_heading"] is True
