"""``pdr.evaluate_track`` from Python against the CLI's ``pdr eval track`` on the same
recordings (ILC site1 from ../shared/data, or the fixtures), best of three each, and a
check that both give the same JSON. Printed, not asserted.

    python python/benchmarks/bench_eval.py [PDR_BIN]
"""

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pdr

ROOT = Path(__file__).resolve().parents[2]
DATA = Path(os.environ.get("PDR_DATA", ROOT.parent / "shared" / "data"))
SITE = DATA / "ilc" / "site1"
if not SITE.exists():
    SITE = ROOT / "tests/fixtures/ilc/site1"
    print(f"note: the data sets are not there; timing the fixtures ({SITE})", file=sys.stderr)
EXE = sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "target/release/pdr")


def best_of(n, f):
    best, out = float("inf"), None
    for _ in range(n):
        t0 = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t0)
    return best, out


cli_s, cli_out = best_of(3, lambda: subprocess.run([EXE, "eval", "track", str(SITE), "--map", "auto", "--json"], capture_output=True, text=True, check=True).stdout)
# Cold: a fresh interpreter each time (maps loaded anew, as the CLI does); warm: the
# process's map cache already filled (a notebook's second call).
cold = (
    "import sys, time, json, pdr; t0 = time.perf_counter(); "
    "r = pdr.evaluate_track(sys.argv[1], map='auto'); "
    "print(time.perf_counter() - t0); print(json.dumps(r))"
)
runs = [subprocess.run([sys.executable, "-c", cold, str(SITE)], capture_output=True, text=True, check=True).stdout.split("\n", 1) for _ in range(3)]
py_cold = min(float(r[0]) for r in runs)
py_out = json.loads(runs[0][1])
py_warm, _ = best_of(3, lambda: pdr.evaluate_track(SITE, map="auto"))
same = json.loads(cli_out) == py_out
n = len(py_out["recordings"])
print(
    f"{n} recordings: CLI {cli_s:.2f} s (whole process), Python {py_cold:.2f} s cold "
    f"({100 * (py_cold / cli_s - 1):+.1f} %), {py_warm:.2f} s warm; same JSON: {same}"
)
