#!/usr/bin/python3
"""tests/pipeline/test_stability.py: smoke test of pipeline/stability (`make
stability`, issues 5 and 7).

1. The classifier on fake runs: a process killed by SIGSEGV is a crash, one that runs
   past the limit is hang/timeout, exit 1 with a message is a clean failure, exit 1
   without one is "no output", exit 0 without the file is "no output"; the NaN scan
   finds a NaN in a legacy .vtk and none in a clean one.
2. The quick study (STABILITY_QUICK=1: a 3 mm disc, 4 forward and 2 enforce runs, about
   10 s on a loaded 2-core machine) in a temporary folder: stability.csv has one row per
   run with the documented columns, the defaults converge with steps and iterations from
   the metadata, the two bad settings are clean failures whose message names the key,
   and stability.md holds the table and the counts.
Prints only the harness's RESULT line on success; exit 0 passed or skipped, 1 failed.
"""
import csv
import importlib.machinery
import importlib.util
import os
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.environ.get("FINESSE_BIN", os.path.join(ROOT, "bin"))
SCRIPT = os.path.join(ROOT, "pipeline", "stability")
failures = []


def check(cond, msg):
    if not cond:
        failures.append(msg)


def load_script():
    loader = importlib.machinery.SourceFileLoader("stability", SCRIPT)
    spec = importlib.util.spec_from_loader("stability", loader)
    mod = importlib.util.module_from_spec(spec)
    loader.exec_module(mod)
    return mod


def classifier(st, tmp):
    os.makedirs(os.path.join(tmp, "logs"), exist_ok=True)
    cases = [
        ("segv", ["sh", "-c", "kill -SEGV $$"], "crash"),
        ("sleep", ["sleep", "10"], "hang/timeout"),
        ("fail", ["sh", "-c", "echo 'x: error: bad thing' >&2; exit 1"], "clean failure"),
        ("silent", ["sh", "-c", "exit 1"], "no output"),
        ("nofile", ["true"], "no output"),
        ("exit3", ["sh", "-c", "exit 3"], "crash"),
    ]
    for rid, argv, want in cases:
        r = st.Run(rid, "forward", "test", "p", "v", "m", argv, "out-%s.vtkhdf" % rid)
        st.execute(r, 0.5, tmp)
        check(r.status == want, "%s: outcome %r, expected %r (%s)" % (rid, r.status, want, r.message))
    check("bad thing" in st.execute(st.Run("f2", "forward", "t", "p", "v", "m", cases[2][1],
                                           "o.vtkhdf"), 5, tmp).message, "message not recorded")
    clean = os.path.join(tmp, "clean.vtk")
    st.write_vtk_surface(clean, "t", [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)], [[0, 1, 2]])
    check(st.scan_nan(clean) == "", "NaN reported in a clean .vtk")
    bad = os.path.join(tmp, "bad.vtk")
    st.write_vtk_surface(bad, "t", [(0.0, 0.0, 0.0), (1.0, float("nan"), 0.0), (0.0, 1.0, 0.0)],
                         [[0, 1, 2]])
    check(st.scan_nan(bad) != "", "NaN not found in a .vtk holding one")


def quick_study(tmp):
    env = dict(os.environ, STABILITY_QUICK="1")
    out = os.path.join(tmp, "study")
    p = subprocess.run([SCRIPT, "--bin", BIN, "--out", out, "--timeout", "60"], env=env,
                       capture_output=True, text=True, timeout=120)
    check(p.returncode == 0, "quick study exit %d: %s" % (p.returncode, p.stderr.strip()[-300:]))
    if p.returncode != 0:
        return
    with open(os.path.join(out, "stability.csv")) as f:
        rows = list(csv.DictReader(f))
    byid = {r["id"]: r for r in rows}
    check(len(rows) == 6, "quick study: %d rows, expected 6" % len(rows))
    for rid in ("truth", "finesse", "c0-10", "enf-default"):
        r = byid.get(rid)
        check(r is not None and r["outcome"] == "converged",
              "%s: %s" % (rid, r and (r["outcome"], r["message"])))
        if r and r["outcome"] == "converged":
            check(int(r["steps"]) >= 1 and int(r["iterations"]) >= 1,
                  "%s: steps %r iterations %r" % (rid, r["steps"], r["iterations"]))
    for rid, key in (("bad-thickness", "thickness"), ("enf-bad-tol", "al_tolerance")):
        r = byid.get(rid)
        check(r is not None and r["outcome"] == "clean failure" and key in r["message"],
              "%s: %s" % (rid, r and (r["outcome"], r["message"])))
    check(byid.get("enf-default", {}).get("gap_rms_mm", "") != "", "enforce gap RMS missing")
    with open(os.path.join(out, "stability.md")) as f:
        md = f.read()
    check("| id | parameter" in md and "converged 4" in md and "clean failure 2" in md,
          "stability.md lacks the table or the counts")


def main():
    for s in ("synth", "loft", "forward", "target", "enforce"):
        if not os.access(os.path.join(BIN, "finesse-" + s), os.X_OK):
            print("SKIP test_stability: %s/finesse-%s not built" % (BIN, s))
            print("RESULT 0 0 1")
            return 0
    if not shutil.which("h5dump"):
        print("SKIP test_stability: h5dump not installed")
        print("RESULT 0 0 1")
        return 0
    tmp = tempfile.mkdtemp(prefix="finesse-stability-")
    try:
        st = load_script()
        classifier(st, tmp)
        quick_study(tmp)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    for f in failures:
        print("FAIL: " + f)
    print("RESULT %d %d 0" % (0 if failures else 1, 1 if failures else 0))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
