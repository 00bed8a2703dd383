#!/usr/bin/python3
"""tests/pipeline/test_realdata.py: the real-geometry case files (issue 7, "Real
geometry"): pipeline/cases/texas-healthy, texas-diseased, texas-healthy-fe and
texas-diseased-fe (the prescribed free edge read off the target) parse, their settings pass
`finesse-settings check`, pipeline/case-info gives the facts the chain needs, and every
file they name exists in ../shared/data/texas-trivalve-1.1 (Texas TriValve 1.1, CC-BY
4.0, Mathur et al. 2022, Rausch lab; read in place, never copied).

Cheap (no stage runs beyond finesse-settings).  Skips plainly when the data folder or
the settings binary (FINESSE_BIN, default bin/) is absent.  Prints the harness's RESULT
line (tests/run); exit status 0 passed or skipped, 1 failed.
"""
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.environ.get("FINESSE_BIN", os.path.join(ROOT, "bin"))
DATA = os.path.normpath(os.path.join(ROOT, "..", "shared", "data", "texas-trivalve-1.1"))
# case -> annulus motion: the healthy source moves its annulus (median 0.92 mm), the
# diseased one holds it fixed (case.txt), so that case pins it
CASES = {"texas-healthy": "yes", "texas-diseased": "no", "texas-healthy-fe": "yes", "texas-diseased-fe": "no"}
# case -> FREE_EDGE: the -fe cases prescribe the free edge read off their targets
FREE_EDGE = {"texas-healthy-fe": "yes", "texas-diseased-fe": "yes"}
FILE_KEYS = ("mesh", "annulus", "free_edge", "commissures", "free_edge_commissures",
             "systolic_annulus", "target")
failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print("FAIL " + message)


def main():
    settings = os.path.join(BIN, "finesse-settings")
    if not os.path.isdir(DATA):
        print("SKIP real-geometry cases: %s is absent" % DATA)
        print("RESULT 0 0 1")
        return 0
    if not os.access(settings, os.X_OK):
        print("SKIP real-geometry cases: %s is not built (set FINESSE_BIN)" % settings)
        print("RESULT 0 0 1")
        return 0
    for name, annulus in CASES.items():
        folder = os.path.join(ROOT, "pipeline", "cases", name)
        ini = os.path.join(folder, "case.ini")
        info = subprocess.run([os.path.join(ROOT, "pipeline", "case-info"), folder],
                              capture_output=True, text=True)
        words = info.stdout.split()
        check(info.returncode == 0 and len(words) == 6 and words[0] != "?",
              "%s: pipeline/case-info failed: %s" % (name, info.stdout + info.stderr))
        if len(words) == 6:
            # NAME KIND ANNULUS TARGET INI FREE_EDGE: a real case named after its folder,
            # with the CEF or (FREE_EDGE yes) a prescribed free edge
            fe = FREE_EDGE.get(name, "no")
            check(words[:3] == [name, "real", annulus] and words[5] == fe,
                  "%s: case-info says %s, expected '%s real %s ... %s'" % (name, words, name, annulus, fe))
        proc = subprocess.run([settings, "check", ini], capture_output=True, text=True)
        check(proc.returncode == 0, "%s: finesse-settings check failed: %s" % (name, proc.stderr))
        proc = subprocess.run([settings, "json", ini], capture_output=True, text=True)
        if proc.returncode != 0:
            check(False, "%s: finesse-settings json failed: %s" % (name, proc.stderr))
            continue
        s = json.loads(proc.stdout)
        check(s["case"]["name"] == name, "%s: [case] name is %r" % (name, s["case"]["name"]))
        check(s["case"]["kind"] == "real", "%s: [case] kind is %r" % (name, s["case"]["kind"]))
        check("commissure" in s["enforce"]["omit_regions"],
              "%s: the commissures are not omitted (issue 7)" % name)
        variant = name.split("-")[1]  # the data folder: healthy or diseased
        for key in FILE_KEYS:
            value = s["case"][key]
            path = os.path.normpath(os.path.join(folder, value))
            check(os.path.isfile(path), "%s: [case] %s = %s: %s does not exist" % (name, key, value, path))
            # the case reads the data in place: never a copy inside the repository
            check(path.startswith(os.path.join(DATA, variant) + os.sep),
                  "%s: [case] %s = %s is not in %s" % (name, key, value, os.path.join(DATA, variant)))
    print("RESULT %d %d 0" % (0 if failures else 1, 1 if failures else 0))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
