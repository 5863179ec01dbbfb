import json

import numpy as np
import pytest

import pdr
from conftest import DATA, FIXTURES, ILC_B1, ILC_TRACE, needs_data
from test_attitude import merged


def errors_at_waypoints(traj, wp):
    p = traj.position_at(wp[1:, 0])
    return np.hypot(p[:, 0] - wp[1:, 1], p[:, 1] - wp[1:, 2])


def test_track_on_the_floor_plan_beats_dead_reckoning():
    rec = pdr.read(ILC_TRACE)
    run = pdr.track(rec, map=ILC_B1, particles=1000)
    assert run.filter is not None and run.best is run.filter
    assert len(run.steps_t) == len(run.steps_length) > 50
    wp = rec.truth.waypoints
    pf, shs = errors_at_waypoints(run.filter, wp).mean(), errors_at_waypoints(run.shs, wp).mean()
    assert pf < 6.0 and pf < shs, (pf, shs)
    assert np.all(run.filter.std[1:] > 0)
    # Deterministic for a seed.
    again = pdr.track(rec, map=pdr.load_map(ILC_B1), particles=1000)
    np.testing.assert_array_equal(again.filter.x, run.filter.x)
    assert not np.array_equal(pdr.track(rec, map=ILC_B1, particles=1000, seed=2).filter.x, run.filter.x)
    no_map = pdr.track(rec)
    assert no_map.filter is None and no_map.best is no_map.shs


def test_trajectory_to_pandas():
    pd = pytest.importorskip("pandas")
    run = pdr.track(pdr.read(ILC_TRACE), map="auto", particles=300, smoothing="all")
    df = run.smoothed.to_pandas()
    assert isinstance(df, pd.DataFrame) and list(df.columns) == ["x", "y", "heading", "std_x", "std_y", "floor"]
    assert len(df) == len(run.smoothed) and df.index.name == "t"


def test_streaming_tracker_equals_track():
    rec = pdr.read(ILC_TRACE)
    t0, x0, y0 = rec.truth.waypoints[0]
    # The streaming tracker's heading is the forward filter's: so is the batch run's here.
    s = pdr.Settings(filter={"particles": 500}, attitude={"smooth_heading": False})
    run = pdr.track(rec, map=ILC_B1, settings=s)
    tr = pdr.Tracker(s, pdr.load_map(ILC_B1), start=(x0, y0), t0=t0)
    ups = []
    push = (tr.push_gyro, tr.push_accel, tr.push_mag)
    for t, order, v in merged(rec):
        ups += push[order](t, v)
    ups += tr.finish()
    filtered = [u for u in ups if isinstance(u, pdr.PoseUpdate) and u.kind == "filtered"]
    steps = [u for u in ups if isinstance(u, pdr.StepUpdate)]
    assert len(steps) == len(run.steps_t)
    assert len(filtered) == len(run.filter)
    xy = np.array([[u.x, u.y] for u in filtered])
    assert np.max(np.abs(xy - run.filter.xy)) <= 1e-9
    dr = [u for u in ups if isinstance(u, pdr.PoseUpdate) and u.kind == "dead_reckoned"]
    assert np.max(np.abs(np.array([[u.x, u.y] for u in dr]) - run.shs.xy)) <= 1e-9


def test_tracker_rejects_bad_input():
    with pytest.raises(pdr.SettingsError, match="wall|free|walkable|outside"):
        pdr.Tracker(map=pdr.load_map(ILC_B1), start="-500,-500")
    tr = pdr.Tracker()
    tr.push_accel(1.0, [0, 0, 9.81])
    with pytest.raises(pdr.InvalidArray):
        tr.push_accel(0.5, [0, 0, 9.81])
    with pytest.raises(pdr.InvalidArray):
        tr.push_gyro(1.0, [np.inf, 0, 0])


def test_streaming_tracker_tells_an_accelerometer_gap():
    tr = pdr.Tracker()
    for t in list(np.arange(0.0, 10.0, 0.01)) + list(np.arange(15.0, 20.0, 0.01)):
        tr.push_accel(float(t), [0, 0, 9.81])
        tr.push_gyro(float(t), [0, 0, 0])
        tr.push_mag(float(t), [20, 0, -40])
    tr.finish()
    gaps = [n for n in tr.notes() if "accelerometer stops" in n]
    assert len(gaps) == 1 and "5.0 s at t = 10.0 s" in gaps[0], tr.notes()


def test_simulated_walk_with_true_door_events(tmp_path):
    folder = pdr.simulate(tmp_path / "walk", minutes=1.5, seed=3)
    rec = pdr.read(folder)
    assert "watch" in [d.name for d in rec.devices] and rec.truth.events
    plain = pdr.track(rec, map="auto", particles=1000)
    doors = pdr.track(rec, map="auto", particles=1000, events="truth")
    assert any(e[1] == "door" for e in doors.events)
    wp = rec.truth.waypoints
    e_doors = errors_at_waypoints(doors.filter, wp).mean()
    assert e_doors < 3.0, e_doors
    assert e_doors <= errors_at_waypoints(plain.filter, wp).mean() + 0.5
    # The same true doors given as a Python list: the same run.
    mine = [(t, kind) for t, kind, _, _ in rec.truth.events if kind == "door"]
    listed = pdr.track(rec, map="auto", particles=1000, events=mine)
    np.testing.assert_array_equal(listed.filter.x, doors.filter.x)
    with pytest.raises(pdr.InvalidArray):
        pdr.track(rec, map="auto", events=[(float("nan"), "door")])


def test_evaluate_track_equals_the_cli_json(cli):
    folder = FIXTURES / "ilc" / "site1"
    want = json.loads(cli("eval", "track", folder, "--map", "auto", "--particles", "500", "--json"))
    s = pdr.Settings(filter={"particles": 500})
    got = pdr.evaluate_track(folder, map="auto", settings=s)
    assert got == want
    assert got["pooled"]["filter"]["all"]["n"] > 20
    assert pdr.batch.evaluate(folder, map="auto", settings=s) == want


def dask_client():
    distributed = pytest.importorskip("dask.distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    return cluster, distributed.Client(cluster)


def test_dask_cluster_equals_the_cli_json(cli):
    folder = FIXTURES / "ilc" / "site1"
    want = json.loads(cli("eval", "track", folder, "--map", "auto", "--particles", "500", "--json"))
    cluster, client = dask_client()
    try:
        s = pdr.Settings(filter={"particles": 500})
        assert pdr.batch.evaluate(folder, map="auto", settings=s, client=client) == want
        sweep = pdr.batch.sweep(folder, {"filter.particles": [300, 500]}, map="auto", client=client)
        assert [x[0].filter.particles for x in sweep] == [300, 500]
        assert sweep[1][1] == want
        # A file that is not a recording fails alone, as in the CLI.
        res = pdr.batch.pool(["nope.csv"], [pdr.batch.score_one("nope.csv", None, None)])
        assert res["failed"][0]["path"] == "nope.csv" and not res["recordings"]
    finally:
        client.close()
        cluster.close()


@pytest.mark.data
@needs_data("ilc", "site1")
def test_dask_on_the_shared_site1_traces_equals_the_cli(cli):
    folder = DATA / "ilc" / "site1"
    want = json.loads(cli("eval", "track", folder, "--map", "auto", "--json"))
    cluster, client = dask_client()
    try:
        got = pdr.batch.evaluate(folder, map="auto", client=client)
    finally:
        client.close()
        cluster.close()
    assert got == want
    assert len(got["recordings"]) >= 100
    # The track issue's floor: the filter's pooled mean on site1 under 3.5 m.
    assert got["pooled"]["filter"]["all"]["mean"] < 3.5


def test_six_axis_streaming_tracker_needs_no_magnetometer():
    rec = pdr.read(ILC_TRACE)
    t0, x0, y0 = rec.truth.waypoints[0]
    s = pdr.Settings(filter={"particles": 500})
    tr = pdr.Tracker(s, pdr.load_map(ILC_B1), start=(x0, y0), t0=t0, six_axis=True)
    ups = []
    push = (tr.push_gyro, tr.push_accel)
    for t, order, v in merged(rec):
        if order < 2:  # the magnetometer left out
            ups += push[order](t, v)
    ups += tr.finish()
    steps = [u for u in ups if isinstance(u, pdr.StepUpdate)]
    filtered = [u for u in ups if isinstance(u, pdr.PoseUpdate) and u.kind == "filtered"]
    assert len(steps) > 20 and all(u.heading is not None for u in steps[2:])
    assert len(filtered) > 20


def test_streaming_tracker_floor_changes_from_pressure():
    # 10 Hz pressure: 60 s on a floor, 15 s down 3.5 m (0.41 hPa), 40 s on the floor below.
    tr = pdr.Tracker(start_floor=2)
    changes = []
    for i in range(1150):
        t = i / 10.0
        z = -3.5 * min(max((t - 60.0) / 15.0, 0.0), 1.0)
        p = 980.0 * np.exp(-z / 8434.4) + 0.01 * np.sin(7.0 * i)
        changes += [u for u in tr.push_pressure(t, p) if isinstance(u, pdr.FloorChangeUpdate)]
    changes += [u for u in tr.finish() if isinstance(u, pdr.FloorChangeUpdate)]
    assert len(changes) == 1 and changes[0].floors == -1
    assert abs(changes[0].t - 67.5) < 6.0 and abs(changes[0].height_m + 3.5) < 0.3
    with pytest.raises(pdr.InvalidArray):
        tr2 = pdr.Tracker()
        tr2.push_pressure(1.0, float("nan"))


def test_streaming_tracker_through_a_building(cli, tmp_path):
    # The simulator's three-floor office: the particles follow the barometer's floor
    # changes through the stairs and the lift, and the filtered poses carry the floor.
    folder = tmp_path / "tower"
    cli("simulate", "--building", "--minutes", "3", "--seed", "2", "-o", folder)
    rec = pdr.read(folder)
    wp, floors = rec.truth.waypoints, rec.truth.waypoint_floors
    start = int(floors[0])
    tr = pdr.Tracker(
        start=(wp[0, 1], wp[0, 2]), t0=wp[0, 0], start_floor=start, building=folder / "building.toml"
    )
    items = []
    for order, kind in enumerate(("gyroscope", "accelerometer", "magnetometer", "pressure")):
        s = rec.streams[kind]
        items += [(t, order, v) for t, v in zip(s.t, s.values)]
    items.sort(key=lambda x: (x[0], x[1]))
    push = (tr.push_gyro, tr.push_accel, tr.push_mag, lambda t, v: tr.push_pressure(t, v[0]))
    ups = []
    for t, order, v in items:
        ups += push[order](t, v)
    ups += tr.finish()
    changes = [u for u in ups if isinstance(u, pdr.FloorChangeUpdate)]
    assert len(changes) >= 2 and all(c.via in ("stairs", "lift") for c in changes)
    filtered = [u for u in ups if isinstance(u, pdr.PoseUpdate) and u.kind == "filtered"]
    ft = np.array([u.t for u in filtered])
    hits = [filtered[i].floor == int(f) for (t, _, _), f in zip(wp, floors) if (i := np.searchsorted(ft, t, "right") - 1) >= 0]
    # Measured: 0.86 of the waypoints (a change is known 8 s after its climb).
    assert np.mean(hits) >= 0.75, np.mean(hits)
    with pytest.raises(pdr.SettingsError, match="floor 9"):
        pdr.Tracker(building=folder / "building.toml", start_floor=9)
