# %% [markdown]
# # pdr from Python: a recording to a trajectory on its floor plan
#
# A notebook in percent format (Jupyter, VS Code and jupytext open it as cells; CI runs it
# as a script from the repository root). It uses only the repository: a trimmed ILC trace
# from a shopping mall with its floor plan, and a simulated phone + watch walk.

# %%
import tempfile
from pathlib import Path

import numpy as np

import pdr

ROOT = Path(__file__).resolve().parents[2]
FLOOR = ROOT / "tests/fixtures/ilc/site1/B1"
rec = pdr.read(FLOOR / "path_data_files/5dda14b6c5b77e0006b1753d.txt.gz")
print(rec)
gyr = rec.streams["gyroscope"]
print(f"gyroscope: {gyr.values.shape} in {gyr.unit} at {gyr.rate_hz:.0f} Hz")

# %% [markdown]
# ## Attitude from arrays (numpy in, numpy out)

# %%
acc, mag = rec.streams["accelerometer"], rec.streams["magnetometer"]
q = pdr.estimate_attitude(gyr.t, gyr.values, acc.values, mag.values, t_acc=acc.t, t_mag=mag.t)
ok = ~np.isnan(q[:, 0])
w, x, y, z = q[ok].T
yaw = np.degrees(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))
print(f"{ok.sum()} of {len(q)} gyroscope samples have an attitude; yaw spans {yaw.min():.0f}° to {yaw.max():.0f}°")

# %% [markdown]
# ## Steps, then the whole chain on the floor plan

# %%
steps = pdr.detect_steps(rec)
print(f"{len(steps)} steps, median cadence {np.nanmedian(steps.frequency_hz):.2f} Hz")

floor = pdr.load_map(FLOOR)
run = pdr.track(rec, map=floor, settings=pdr.Settings(filter={"particles": 1000}))
wp = rec.truth.waypoints
for name, traj in (("step-and-heading", run.shs), ("particle filter", run.filter)):
    p = traj.position_at(wp[1:, 0])
    err = np.hypot(p[:, 0] - wp[1:, 1], p[:, 1] - wp[1:, 2])
    print(f"{name:>17}: mean error {err.mean():.2f} m at {len(err)} waypoints")

# %% [markdown]
# ## Streaming: the same chain sample by sample, as an app would run it

# %%
tracker = pdr.Tracker(pdr.Settings(filter={"particles": 1000}), floor, start=wp[0, 1:], t0=wp[0, 0])
merged = sorted(
    [(t, 0, v) for t, v in zip(gyr.t, gyr.values)]
    + [(t, 1, v) for t, v in zip(acc.t, acc.values)]
    + [(t, 2, v) for t, v in zip(mag.t, mag.values)],
    key=lambda s: (s[0], s[1]),
)
push = (tracker.push_gyro, tracker.push_accel, tracker.push_mag)
live = [u for t, k, v in merged for u in push[k](t, v) if isinstance(u, pdr.PoseUpdate) and u.kind == "filtered"]
print(f"live: {len(live)} filtered poses; the last at ({live[-1].x:.1f}, {live[-1].y:.1f}) m "
      f"(batch: ({run.filter.x[-1]:.1f}, {run.filter.y[-1]:.1f}) m)")

# %% [markdown]
# ## A simulated walk with door events, and batch evaluation

# %%
with tempfile.TemporaryDirectory() as tmp:
    walk = pdr.simulate(Path(tmp) / "walk", minutes=1.0, seed=7)
    sim = pdr.read(walk)
    doors = pdr.track(sim, map="auto", events="truth", particles=1000)
    print(f"simulated: {len(sim.truth.steps)} true steps, {sum(e[1] == 'door' for e in doors.events)} door events")

result = pdr.evaluate_track(ROOT / "tests/fixtures/ilc/site1", map="auto", settings=pdr.Settings(filter={"particles": 500}))
for method, groups in result["pooled"].items():
    s = groups["all"]
    print(f"{method:>8}: n {s['n']}, mean {s['mean']:.2f} m, p75 {s['p75']:.2f} m")
