import numpy as np
import pytest

import pdr
from conftest import ILC_TRACE, NEXUS5, FIXTURES


def test_read_ilc_trace_streams_and_truth():
    rec = pdr.read(ILC_TRACE)
    assert rec.format == "ilc"
    g = rec.streams["gyroscope"]
    assert g.values.shape == (2092, 3) and g.t.shape == (2092,)
    assert g.unit == "rad/s" and g.columns == ["x", "y", "z"]
    assert np.all(np.diff(g.t) >= 0)
    # Gravity is in the accelerometer: its mean magnitude is g within 5 %.
    a = rec.streams["accelerometer"].values
    assert abs(np.linalg.norm(a, axis=1).mean() - 9.81) < 0.5
    wp = rec.truth.waypoints
    assert wp.shape[1] == 3 and len(wp) >= 2
    assert rec.meta["floor"] == "B1"
    assert "ilc" in repr(rec)


def test_read_folder_with_orientation_truth():
    rec = pdr.read(NEXUS5)
    t, q = rec.truth.orientation
    assert q.shape == (len(t), 4)
    assert np.allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-6)


def test_from_arrays_round_trip_and_pandas():
    t = np.arange(0, 10, 0.01)
    acc = np.column_stack([np.zeros_like(t), np.zeros_like(t), 9.81 + np.sin(2 * np.pi * 2 * t)])
    rec = pdr.Recording.from_arrays(accelerometer=(t, acc), steps=[1.0, 1.5], name="mine", height_m=1.8)
    assert rec.name == "mine" and rec.meta["person_height_m"] == 1.8
    np.testing.assert_array_equal(rec.streams["accelerometer"].values, acc)
    np.testing.assert_array_equal(rec.truth.steps, [1.0, 1.5])
    pd = pytest.importorskip("pandas")
    df = rec.to_pandas("accelerometer")
    assert isinstance(df, pd.DataFrame) and list(df.columns) == ["x", "y", "z"] and len(df) == len(t)


@pytest.mark.parametrize(
    "t, v, what",
    [
        (np.arange(5.0), np.zeros((5, 2)), "shape"),
        (np.arange(5.0), np.zeros((4, 3)), "shape"),
        (np.array([0, 1, np.nan, 3, 4.0]), np.zeros((5, 3)), "finite"),
        (np.array([0, 1, 0.5, 3, 4.0]), np.zeros((5, 3)), "backwards"),
        (np.arange(5.0), np.full((5, 3), np.inf), "finite"),
        (np.arange(5.0), np.full((5, 3), 1e308), "beyond any sensor"),
        (np.array([0, 1, 2, 3, 1e300]), np.zeros((5, 3)), "not a clock"),
    ],
)
def test_bad_arrays_raise(t, v, what):
    with pytest.raises(pdr.InvalidArray, match=what):
        pdr.Recording.from_arrays(accelerometer=(t, v))


def test_errors_carry_file_and_line(tmp_path):
    with pytest.raises(pdr.ReadError) as e:
        pdr.read(tmp_path / "missing.csv")
    assert isinstance(e.value, OSError) and e.value.path.endswith("missing.csv")
    bad = tmp_path / "walk.csv"
    bad.write_text("t,ax,ay,az\n0.00,0,0,9.8\n0.01,0,zero,9.8\n")
    with pytest.raises(pdr.BadInput) as e:
        pdr.read(bad)
    assert e.value.line == 3 and e.value.path == str(bad) and f"{bad}:3" in str(e.value)
    with pytest.raises(pdr.SettingsError):
        pdr.read(bad, format="no-such-format")


def test_missing_sensor_is_its_own_exception():
    t = np.arange(0, 5, 0.01)
    rec = pdr.Recording.from_arrays(accelerometer=(t, np.tile([0, 0, 9.81], (len(t), 1))))
    with pytest.raises(pdr.MissingSensor, match="gyroscope"):
        pdr.attitude(rec)


def test_find_recordings_in_a_folder():
    found = pdr.find_recordings(FIXTURES / "ilc" / "site1")
    assert len(found) == 3 and all(p.endswith(".txt.gz") for p in found)


def test_ipin_logfile_waypoints_in_metres_with_floors(tmp_path):
    p = tmp_path / "log.txt"
    p.write_text(
        "% LogFile created by the 'GetSensorData' App for Android.\n% Model: \tSM-A520F\n"
        + "".join(f"ACCE;{0.02 * i:.3f};{100 + 0.02 * i:.3f};0.1;0.2;9.8;3\n" for i in range(50))
        + "POSI;0.10;1;49.4441000;11.0851000;0;0\nPOSI;0.90;2;49.4441900;11.0852000;-2;0\n",
        encoding="latin-1",
    )
    rec = pdr.read(p)
    assert rec.format == "ipin" and rec.devices[0].model == "SM-A520F"
    wp = rec.truth.waypoints
    assert wp[0].tolist() == [0.1, 0.0, 0.0]
    assert abs(wp[1, 1] - 7.244) < 0.01 and abs(wp[1, 2] - 10.019) < 0.01
    assert rec.truth.waypoint_floors.tolist() == [0.0, -2.0]
