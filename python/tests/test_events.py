import json

import numpy as np
import pytest

import pdr


@pytest.fixture(scope="module")
def walk(tmp_path_factory):
    out = tmp_path_factory.mktemp("sim") / "walk"
    pdr.simulate(out, minutes=3, seed=3)
    return pdr.read(out)


def test_detect_events_finds_the_doors_of_a_simulated_walk(walk):
    d = pdr.detect_events(walk)
    doors = [e for e in d.events if e.kind == "door"]
    true_doors = [e for e in walk.truth.events if e[1] == "door"]
    assert len(true_doors) >= 3
    assert len(doors) == len(true_doors), (doors, true_doors)
    for e in doors:
        assert min(abs(e.t - t[0]) for t in true_doors) < 1.0, e
    assert any(e.kind == "still" for e in d.events)
    assert [e.t for e in d.events] == sorted(e.t for e in d.events)
    # The simulator's watch runs 0.37 s ahead; the estimate finds it.
    assert abs(d.watch_offset_s - 0.37) < 0.01, d
    assert any("watch clock offset" in n for n in d.notes), d.notes


def test_the_command_line_finds_the_same_events(walk, cli):
    d = pdr.detect_events(walk)
    got = json.loads(cli("events", walk.source, "--json"))["events"]
    assert [(round(e["t"], 6), e["type"]) for e in got] == [(round(e.t, 6), e.kind) for e in d.events]


def test_the_streaming_detector_gives_the_batch_events(walk):
    d = pdr.detect_events(walk)
    phone, watch = walk.devices[0], walk.devices[1]
    steps = pdr.detect_steps(walk).t
    det = pdr.EventDetector(wrist="watch", watch_offset=d.watch_offset_s)
    off = d.watch_offset_s
    # Every sample in time order (the watch by its time on the phone's clock).
    samples = []
    for rank, kind, dev, shift in [(0, "gyroscope", phone, 0.0), (1, "accelerometer", phone, 0.0), (2, "pressure", phone, 0.0), (3, "gyroscope", watch, off)]:
        s = dev.streams.get(kind)
        if s is not None:
            samples += [(t - shift, rank, t, v) for t, v in zip(s.t, s.values)]
    samples.sort(key=lambda x: (x[0], x[1]))
    found, k = [], 0
    for _, rank, t, v in samples:
        if rank == 0:
            found += det.push_gyro(t, v)
        elif rank == 1:
            while k < len(steps) and steps[k] <= t:
                det.push_step(steps[k])
                k += 1
            found += det.push_acc(t, v)
        elif rank == 2:
            found += det.push_pressure(t, v[0])
        else:
            det.push_watch_gyro(t, v)
    for s in steps[k:]:
        det.push_step(s)
    found += det.finish()
    found.sort(key=lambda e: e.t)
    assert [(e.t, e.kind) for e in found] == [(e.t, e.kind) for e in d.events]


def test_bad_input_to_the_streaming_detector_is_an_error():
    with pytest.raises(pdr.InvalidArray, match="wrist"):
        pdr.EventDetector(wrist="elbow")
    det = pdr.EventDetector(wrist="none")
    with pytest.raises(pdr.InvalidArray):
        det.push_acc(float("nan"), [0, 0, 9.8])
    det.push_acc(1.0, [0, 0, 9.8])
    with pytest.raises(pdr.InvalidArray, match="backwards"):
        det.push_acc(0.5, [0, 0, 9.8])
