#!/usr/bin/python3
"""tests/pipeline/test_recovery_tc2.py: the synthetic recovery of TC2 (issue 7), `make tc2`
end to end: the truth with chordae and contact, its own mid-surface as the target, the
FINESSE forward run with a CEF (2 N) at 0.7 x the pressure, the dynamic enforcement with
the coaptation band left to the contact, BLDM and strain against the truth.

About 5 minutes on one core, so it runs with `make verify` (FINESSE_VERIFY=1) and says
SKIP otherwise.  Bounds: issue 7's for TC3 with a CEF, applied to TC2 (BLDM median
<= 0.1 mm, median |dE1| <= 0.01), and in the enforced belly >= 95 % of the nodes
within +-0.03 of the true E1 (over the whole valve the coaptation band, omitted from
the enforcement, is ~46 % outside it: reported, not bounded).  Measured when written
(12 Dec 2026): BLDM median 0.0185 mm, |dE1| median 0.0037, belly 100 % within 0.03;
session 6 (papillary tips on the axis): 0.0211 mm, 0.0040, belly 100 %.
Prints the harness's RESULT line (tests/run).
"""
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.environ.get("FINESSE_BIN", os.path.join(ROOT, "bin"))
BUILD = os.environ.get("FINESSE_BUILD", os.path.join(ROOT, "build"))
failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print("FAIL " + message)
    return condition


def main():
    if not os.environ.get("FINESSE_VERIFY"):
        print("SKIP TC2 recovery: about 5 minutes, runs with make verify (FINESSE_VERIFY=1)")
        print("RESULT 0 0 1")
        return 0
    with tempfile.TemporaryDirectory(prefix="finesse-tc2-") as runs:
        env = dict(os.environ, OMP_NUM_THREADS="1")
        r = subprocess.run(["make", "--no-print-directory", "BUILD=" + BUILD, "BIN=" + BIN, "RUNS=" + runs,
                            "PIPE_STAGE_DEPS=no", "tc2"], cwd=ROOT, capture_output=True, text=True, env=env)
        if not check(r.returncode == 0, "make tc2 failed:\n" + r.stdout[-3000:] + r.stderr[-3000:]):
            print("RESULT 0 1 0")
            return 1
        s = json.load(open(os.path.join(runs, "tc2", "summary.json")))
        b, e = s["bldm"], s["strain_error"]
        belly = e["regions"]["belly"]
        print("tc2 recovery: BLDM median %.4g [%.4g, %.4g] mm, |dE1| median %.4g, within 0.03 %.3f "
              "(belly %.3f), wall %.0f s" % (b["median"], b["q25"], b["q75"], e["median_abs"], e["within_0.03"],
                                             belly["within_0.03"], s["wall_s"]["total"]))
        check(s["status"] == "ok" and s["enforce"] == "done", "status %r, enforce %r" % (s["status"], s["enforce"]))
        check(b["median"] <= 0.1, "BLDM median %.4g mm > 0.1 (issue 7)" % b["median"])
        check(e["median_abs"] <= 0.01, "median |dE1| %.4g > 0.01 (issue 7)" % e["median_abs"])
        check(belly["within_0.03"] >= 0.95, "belly within 0.03: %.3f < 0.95" % belly["within_0.03"])
    print("RESULT %d %d 0" % (0 if failures else 1, 1 if failures else 0))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
