"""Attitude throughput against the Python filters researchers reach for first.

    python -m venv /tmp/bench && /tmp/bench/bin/pip install ./python imufusion ahrs
    /tmp/bench/bin/python python/benchmarks/bench_attitude.py

On the six Senslogs walks of ../shared/data/attitude (or PDR_DATA; the fixture walk
without them): samples per second of ``pdr.estimate_attitude`` (whole arrays, one call),
of ``imufusion.Ahrs`` driven from a Python loop (the way its examples run it), and of
``ahrs.filters.EKF`` (its batch mode), with each one's error against the motion capture
scored by ``pdr.attitude_error`` (pdr eval attitude's metric, 5 s skipped). imufusion and
ahrs are not dependencies of pdr: install them in the benchmark's own environment.
Samples are gyroscope samples (one attitude each; imufusion and ahrs get the
accelerometer and magnetometer interpolated onto them). Printed, not asserted.
"""

import os

# numpy's BLAS threads spin after use and take a core from whichever library runs next.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
import sys
import time
from pathlib import Path

import numpy as np

import pdr

ROOT = Path(__file__).resolve().parents[2]
DATA = Path(os.environ.get("PDR_DATA", ROOT.parent / "shared" / "data")) / "attitude"
AHRS_MAX = 6000  # ahrs' EKF is slow: time it on the first samples of each walk


def walks():
    if DATA.exists():
        return sorted(p for p in DATA.iterdir() if p.name.startswith("Thibaud_"))
    print(f"note: {DATA} not found; using the fixture walk", file=sys.stderr)
    return [ROOT / "tests/fixtures/attitude/Thibaud_Nexus5_NoDist_Texting"]


def on(t_from, v, t_to):
    return np.column_stack([np.interp(t_to, t_from, v[:, i]) for i in range(v.shape[1])])


def best_of(n, f):
    best, out = float("inf"), None
    for _ in range(n):
        t0 = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t0)
    return best, out


def score(rec, t, q, align=False):
    """pdr's metric. Other libraries use other frame conventions (and their own idea of
    north): with ``align``, their best over the inverse rotation and a constant yaw offset
    (searched in 2° steps), an upper bound on their accuracy."""
    q = np.asarray(q, dtype=float)
    if not align:
        return pdr.attitude_error(rec, t, q)["angle_deg"]["mean"]
    conj = q * np.array([1, -1, -1, -1])
    return min(
        pdr.attitude_error(rec, t, x, declination_deg=d)["angle_deg"]["mean"]
        for x in (q, conj)
        for d in range(-180, 180, 2)
    )


def main():
    try:
        import imufusion
    except ImportError:
        imufusion = None
    try:
        from ahrs.filters import EKF
    except ImportError:
        EKF = None
    rows = []
    for path in walks():
        rec = pdr.read(path)
        g, a, m = (rec.streams[k] for k in ("gyroscope", "accelerometer", "magnetometer"))
        n = len(g)
        dt, q = best_of(3, lambda: pdr.estimate_attitude(g.t, g.values, a.values, m.values, t_acc=a.t, t_mag=m.t))
        ok = ~np.isnan(q[:, 0])
        row = {"walk": path.name, "samples": n, "pdr_sps": n / dt, "pdr_err": score(rec, g.t[ok], q[ok])}
        acc, mag = on(a.t, a.values, g.t), on(m.t, m.values, g.t)
        if imufusion is not None:
            def fusion():
                rate = 1.0 / np.median(np.diff(g.t))
                ahrs = imufusion.Ahrs().set_settings(imufusion.AhrsSettings(sample_rate=rate, convention=imufusion.CONVENTION_ENU))
                out = np.empty((n, 4))
                gyr_deg, acc_g = np.degrees(g.values), acc / 9.80665
                prev = g.t[0]
                for i in range(n):
                    ahrs.set_sample_period(max(g.t[i] - prev, 1e-4))
                    prev = g.t[i]
                    ahrs.update(gyr_deg[i], acc_g[i], mag[i])
                    out[i] = ahrs.get_quaternion()
                return out
            dt_f, qf = best_of(1, fusion)
            row.update(fusion_sps=n / dt_f, fusion_err=score(rec, g.t, qf, align=True))
        if EKF is not None:
            k = min(n, AHRS_MAX)
            rate = 1.0 / np.median(np.diff(g.t))
            dt_e, ekf = best_of(1, lambda: EKF(gyr=g.values[:k], acc=acc[:k], mag=mag[:k], frequency=rate, frame="ENU"))
            row.update(ahrs_sps=k / dt_e, ahrs_err=score(rec, g.t[:k], ekf.Q, align=True))
        rows.append(row)
        print(row, file=sys.stderr)
    print(f"{'walk':36} {'samples':>8} {'pdr S/s':>10} {'err°':>6} {'imufusion S/s':>14} {'err°':>6} {'ratio':>6} {'ahrs EKF S/s':>13} {'err°':>6} {'ratio':>7}")
    for r in rows:
        f = lambda k, fmt: format(r[k], fmt) if k in r else "-"
        ratio_f = f"{r['pdr_sps'] / r['fusion_sps']:.0f}×" if "fusion_sps" in r else "-"
        ratio_a = f"{r['pdr_sps'] / r['ahrs_sps']:.0f}×" if "ahrs_sps" in r else "-"
        print(f"{r['walk']:36} {r['samples']:>8} {r['pdr_sps']:>10.3g} {r['pdr_err']:>6.2f} {f('fusion_sps', '.3g'):>14} {f('fusion_err', '.2f'):>6} {ratio_f:>6} {f('ahrs_sps', '.3g'):>13} {f('ahrs_err', '.2f'):>6} {ratio_a:>7}")


if __name__ == "__main__":
    main()
