#!/usr/bin/python3
"""tests/pipeline/test_pipeline.py: the per-case chain (pipeline/case.mk), the summary,
the nightly batch (failure reason, wall time, HTML page), a step time limit
(pipeline/run-step --timeout), a study's shared forward runs (pipeline/study), the runtime
study's variants of every test case accepted by finesse-settings, and
finesse-report's CSV (issue 9).

Uses a tiny tc1 case (4 mm elements: ~40 nodes, a forward run well under 2 s) in a
temporary folder.  The stage binaries are FINESSE_BIN (default bin/); make is told
(-o) to treat them as up to date so that the test never rebuilds them.  Prints only the
harness's RESULT line on success (tests/run); exit status 0 passed or skipped, 1 failed.
"""
import csv
import contextlib
import io
import json
import os
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.environ.get("FINESSE_BIN", os.path.join(ROOT, "bin"))
BUILD = os.environ.get("FINESSE_BUILD", os.path.join(ROOT, "build"))
failures = []

TINY = """[case]
name = tiny
kind = tc1
annulus = boundary.mrk.json
free_edge =
commissures =
free_edge_commissures =
systolic_annulus =
target = target.vtk
radius = 10 mm
curve_points = 16
[mesh]
element_size = 4 mm
[loads]
pressure = 13.3 kPa
"""


def clean_env(**extra):
    """The environment without the calling make's flags (tests/run may run under make -j)."""
    env = {k: v for k, v in os.environ.items() if k not in ("MAKEFLAGS", "MFLAGS", "MAKELEVEL", "MAKEOVERRIDES")}
    env.update(extra)
    return env


def check(cond, msg):
    if not cond:
        failures.append(msg)
    return cond


def make(runs, *args, quiet=True):
    cmd = ["make", "--no-print-directory", "-C", ROOT, "BIN=" + BIN, "BUILD=" + BUILD, "RUNS=" + runs,
           "PIPE_STAGE_DEPS=no"] + list(args)
    env = clean_env(OMP_NUM_THREADS="1")
    return subprocess.run(cmd, capture_output=True, text=True, env=env)


def steps_run(output):
    """Steps make would run, from `make -n` output (run-step --step NAME)."""
    out = []
    for line in output.splitlines():
        parts = line.split()
        if "pipeline/run-step" in line and "--step" in parts:
            out.append(parts[parts.index("--step") + 1])
    return out


def load_script(name):
    """A pipeline/ script (no .py suffix) as a module."""
    import importlib.machinery
    import types
    loader = importlib.machinery.SourceFileLoader(name.replace("-", "_"), os.path.join(ROOT, "pipeline", name))
    module = types.ModuleType(loader.name)
    loader.exec_module(module)
    return module


def role_stops(run_step, role, ini, run_dir):
    """(True, stderr) when run-step's role_sets stops (sys.exit) for @p role, else (False, stderr)."""
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        try:
            run_step.role_sets(role, ini, BIN, run_dir)
            return False, err.getvalue()
        except SystemExit:
            return True, err.getvalue()


def variant_case(study, source, path, changes):
    """Write @p source (a case file) to @p path with {(section, key): value} set."""
    with open(source) as f:
        lines = f.readlines()
    for (section, key), value in changes.items():
        study.set_key(lines, section, key, value)
    with open(path, "w") as f:
        f.write("".join(lines))
    return path


def check_runtime_variants(tmp):
    """Every variant of the error-against-run-time study, applied to each test case's
    file as pipeline/study applies it, is a valid case for the FINESSE run (a dt_max
    below the default dt_initial was refused by finesse-forward after the truth run);
    a dynamic case varies time steps and enforcement length, a static one load steps."""
    study = load_script("study")
    run_step = load_script("run-step")
    for case in ("tc1", "tc2", "tc3"):
        with open(os.path.join(ROOT, "configs", case + ".ini")) as f:
            text = f.readlines()
        analysis = study.ini_get(text, "solver", "analysis") or "static"
        variants = study.runtime_variants(analysis)
        labels = " ".join(label for label, _ in variants)
        check(("dt max" in labels) == (analysis == "dynamic") and ("max step" in labels) == (analysis != "dynamic"),
              "runtime study of %s (%s): variants %s" % (case, analysis, labels))
        for k, (label, over) in enumerate(variants):
            lines = list(text)
            for dotted, value in over.items():
                sec, key = dotted.split(".", 1)
                if dotted == "pipeline.finesse_set" and study.ini_get(lines, sec, key):
                    value = study.ini_get(lines, sec, key) + "; " + value
                study.set_key(lines, sec, key, value)
            path = os.path.join(tmp, "%s-runtime-%d.ini" % (case, k))
            with open(path, "w") as f:
                f.write("".join(lines))
            sets = run_step.role_sets("finesse", path, BIN, tmp)
            r = subprocess.run([os.path.join(BIN, "finesse-settings"), "json", path] + sets, capture_output=True,
                               text=True)
            check(r.returncode == 0, "runtime study %s '%s': settings refused: %s" % (case, label, r.stderr.strip()))
    # --mesh-sizes picks the mesh variants (a 0.75 mm TC3 truth takes hours); a size
    # without its unit is refused before any case file is written.
    meshes = [label for label, _ in study.runtime_variants("dynamic", ("2 mm", "1.25 mm")) if "mesh" in label]
    check(meshes == ["mesh 2 mm", "mesh 1.25 mm"], "runtime study --mesh-sizes: mesh variants %s" % meshes)
    for k, bad in enumerate(("2 mm,1", "", "2 mm,-1 mm", "2 mm,1 furlong")):
        runs = os.path.join(tmp, "mesh-sizes-runs-%d" % k)
        r = subprocess.run([os.path.join(ROOT, "pipeline", "study"), "runtime", "--cases", "tc1", "--runs", runs,
                            "--bin", BIN, "--mesh-sizes", bad], capture_output=True, text=True)
        check(r.returncode == 2 and "--mesh-sizes" in r.stderr and not os.path.exists(runs),
              "study --mesh-sizes '%s': exit %d, stderr %r" % (bad, r.returncode, r.stderr.strip()))
    # A prescribed-free-edge FINESSE run reads the truth's result (or the motion mapped
    # from curves) as well as settings: never shared, and asking for its key before that
    # file exists prints no error.
    # The free-edge study's variants change the FINESSE run and the free-edge map only:
    # their truth runs read the same settings, so the study runs the truth once.
    keys = []
    for k, (label, over) in enumerate(study.DISCRETE["free-edge"]):
        d = os.path.join(tmp, "fe-study-%d" % k)
        os.makedirs(d, exist_ok=True)
        variant_case(study, os.path.join(ROOT, "configs", "tc3.ini"), os.path.join(d, "case.ini"),
                     {tuple(dotted.split(".", 1)): value for dotted, value in over.items()})
        keys.append(study.forward_key(ROOT, BIN, run_step.role_sets, d, "truth"))
    check(len(keys) == 4 and keys[0] is not None and all(key == keys[0] for key in keys),
          "free-edge study: the truth's settings differ between variants (%d variants)" % len(keys))
    for mode in ("prescribed-free-edge", "free-edge-curve"):
        pfe = os.path.join(tmp, "pfe-" + mode)
        os.makedirs(pfe, exist_ok=True)
        variant_case(study, os.path.join(ROOT, "configs", "tc3.ini"), os.path.join(pfe, "case.ini"),
                     {("pipeline", "finesse_chordae"): mode})
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            key = study.forward_key(ROOT, BIN, run_step.role_sets, pfe, "finesse")
        check(key is None and err.getvalue() == "", "study: %s forward key %r, stderr %r"
              % (mode, key, err.getvalue()))


def check_free_edge_curve_chain(tmp):
    """[pipeline] finesse_chordae = free-edge-curve (a TC3 case file): pipeline/case-info
    says FREE_EDGE yes (configs/tc3.ini itself: no); the chain runs finesse-annulus
    --free-edge after the target and before the FINESSE forward run; run-step hands the
    target step the case's diastolic curve and commissures (relative to the case file)
    with --dense and the two systolic files in the run folder, the free-edge step those
    files, and the FINESSE runs --free-edge DIR/free_edge.vtkhdf with the chordae off and
    the prescribed edge on; before that file exists the FINESSE run stops with a message
    naming it.  A case with two free-edge curves (TC2) is refused with a message.  A real
    case with [loads] prescribed_free_edge on gets the step from its own curves."""
    run_step = load_script("run-step")
    info = subprocess.run([os.path.join(ROOT, "pipeline", "case-info"), os.path.join(ROOT, "configs", "tc3.ini")],
                          capture_output=True, text=True).stdout.split()
    check(info[5:] == ["no"], "case-info configs/tc3.ini: %s (FREE_EDGE no expected)" % info)
    case_dir = os.path.join(tmp, "fec-case")
    run_dir = os.path.join(tmp, "fec-runs", "tc3fec")
    os.makedirs(case_dir)
    os.makedirs(run_dir)
    study = load_script("study")
    ini = variant_case(study, os.path.join(ROOT, "configs", "tc3.ini"), os.path.join(case_dir, "tc3fec.ini"),
                       {("pipeline", "finesse_chordae"): "free-edge-curve"})
    info = subprocess.run([os.path.join(ROOT, "pipeline", "case-info"), ini], capture_output=True, text=True)
    check(info.stdout.split()[5:] == ["yes"], "case-info free-edge-curve: %s (FREE_EDGE yes expected)" % info.stdout)
    r = make(os.path.join(tmp, "fec-runs"), "-n", "CASE=" + ini)
    steps = steps_run(r.stdout)
    check(r.returncode == 0 and "free_edge" in steps and "target" in steps and "forward" in steps
          and steps.index("target") < steps.index("free_edge") < steps.index("forward"),
          "free-edge-curve chain: steps %s (exit %d, %s)" % (steps, r.returncode, r.stderr[-500:]))
    target = run_step.role_sets("target", ini, BIN, run_dir)
    sys_curve = os.path.join(run_dir, "systolic_free_edge.mrk.json")
    sys_comm = os.path.join(run_dir, "systolic_free_edge_commissures.mrk.json")
    expect = ["--free-edge", os.path.join(case_dir, "free_edge.mrk.json"), "--dense", "--free-edge-curve", sys_curve,
              "--commissures", os.path.join(case_dir, "commissures_free_edge.mrk.json"),
              "--systolic-commissures", sys_comm]
    check(target[-len(expect):] == expect, "target role: %s, expected ... %s" % (target, expect))
    fe = run_step.role_sets("free-edge", ini, BIN, run_dir)
    check(fe == ["--systolic", sys_curve, "--systolic-commissures", sys_comm], "free-edge role: %s" % fe)
    # with the systolic free edge read off the target, finesse-annulus needs no files
    ini_t = variant_case(study, ini, os.path.join(case_dir, "tc3fet.ini"),
                         {("case", "systolic_free_edge_from_target"): "yes"})
    fe = run_step.role_sets("free-edge", ini_t, BIN, run_dir)
    check(fe == [], "free-edge role, from the target: %s" % fe)
    stopped, err = role_stops(run_step, "finesse", ini, run_dir)
    check(stopped and "free_edge.vtkhdf" in err, "finesse role before free_edge.vtkhdf: stopped %s, %r"
          % (stopped, err))
    with open(os.path.join(run_dir, "free_edge.vtkhdf"), "w") as f:
        f.write("stand-in")
    fin = run_step.role_sets("finesse", ini, BIN, run_dir)
    joined = " ".join(fin)
    check(fin[:2] == ["--free-edge", os.path.join(run_dir, "free_edge.vtkhdf")] and "chordae.enabled=no" in fin
          and "loads.prescribed_free_edge=yes" in fin and "cef_force" not in joined,
          "finesse role: %s" % fin)
    ini2 = variant_case(study, os.path.join(ROOT, "configs", "tc2.ini"), os.path.join(case_dir, "tc2fec.ini"),
                        {("pipeline", "finesse_chordae"): "free-edge-curve"})
    stopped, err = role_stops(run_step, "target", ini2, run_dir)
    check(stopped and "one" in err and "free_edge" in err, "two free-edge curves: stopped %s, %r" % (stopped, err))
    # A real case with a prescribed free edge: the same step from its own [case] curves
    # (no extra options), and its FINESSE runs read free_edge.vtkhdf; nothing else is set.
    ini3 = variant_case(study, os.path.join(ROOT, "pipeline", "cases", "texas-healthy", "case.ini"),
                        os.path.join(case_dir, "realfe.ini"),
                        {("loads", "prescribed_free_edge"): "yes", ("case", "systolic_free_edge"): "fe_sys.mrk.json"})
    info = subprocess.run([os.path.join(ROOT, "pipeline", "case-info"), ini3], capture_output=True, text=True)
    check(info.stdout.split()[1:2] + info.stdout.split()[5:] == ["real", "yes"],
          "case-info, real case with a prescribed free edge: %s" % info.stdout)
    check(run_step.role_sets("free-edge", ini3, BIN, run_dir) == [], "real free-edge role: extra options")
    fin = run_step.role_sets("finesse", ini3, BIN, run_dir)
    check(fin[:2] == ["--free-edge", os.path.join(run_dir, "free_edge.vtkhdf")] and "chordae.enabled=no" not in fin
          and not any(x.startswith("loads.pressure") for x in fin), "real finesse role: %s" % fin)
    check_enforce_curve_chain(tmp, run_step, study, case_dir)


def check_enforce_curve_chain(tmp, run_step, study, case_dir):
    """[pipeline] enforce_free_edge_curve after a CEF run: case-info says FREE_EDGE
    enforce; the chain maps the free edge (after the target) before the enforcement
    and not before the forward run; the forward run keeps its CEF and gets no
    --free-edge; the enforcement gets --free-edge DIR/free_edge.vtkhdf and
    enforce.free_edge=slide (and stops with a message naming the file before it
    exists); the target step carries the systolic curve.  With a prescribed free edge
    (finesse_chordae = free-edge-curve) the key changes nothing.  A real case with its
    CEF: the same, from its own curves."""
    run_dir = os.path.join(tmp, "efc-runs", "tc3efc")
    os.makedirs(run_dir)
    ini = variant_case(study, os.path.join(ROOT, "configs", "tc3.ini"), os.path.join(case_dir, "tc3efc.ini"),
                       {("pipeline", "enforce_free_edge_curve"): "yes"})
    info = subprocess.run([os.path.join(ROOT, "pipeline", "case-info"), ini], capture_output=True, text=True)
    check(info.stdout.split()[5:] == ["enforce"], "case-info enforce_free_edge_curve: %s" % info.stdout)
    r = make(os.path.join(tmp, "efc-runs"), "-n", "CASE=" + ini)
    steps = steps_run(r.stdout)
    check(r.returncode == 0 and "free_edge" in steps and "enforce" in steps and
          steps.index("target") < steps.index("free_edge") < steps.index("enforce"),
          "enforce_free_edge_curve chain: steps %s (exit %d, %s)" % (steps, r.returncode, r.stderr[-500:]))
    # the forward run does not wait for the map (make -n lists the forward run before it)
    check("forward" in steps and steps.index("forward") < steps.index("free_edge"),
          "enforce_free_edge_curve: the forward run waits for the free-edge map: %s" % steps)
    target = run_step.role_sets("target", ini, BIN, run_dir)
    check("--free-edge-curve" in target, "enforce_free_edge_curve target role: %s" % target)
    fin = run_step.role_sets("finesse", ini, BIN, run_dir)
    check("--free-edge" not in fin and any(x.startswith("loads.cef_force") for x in fin),
          "enforce_free_edge_curve forward role: %s" % fin)
    stopped, err = role_stops(run_step, "enforce", ini, run_dir)
    check(stopped and "free_edge.vtkhdf" in err, "enforce role before free_edge.vtkhdf: stopped %s, %r"
          % (stopped, err))
    with open(os.path.join(run_dir, "free_edge.vtkhdf"), "w") as f:
        f.write("stand-in")
    enf = run_step.role_sets("enforce", ini, BIN, run_dir)
    check(enf[:2] == ["--free-edge", os.path.join(run_dir, "free_edge.vtkhdf")] and "enforce.free_edge=slide" in enf
          and any(x.startswith("loads.cef_force") for x in enf), "enforce role: %s" % enf)
    # with a prescribed edge the enforcement reads the same options as the forward run
    ini_p = variant_case(study, ini, os.path.join(case_dir, "tc3efp.ini"),
                         {("pipeline", "finesse_chordae"): "free-edge-curve"})
    check(run_step.role_sets("enforce", ini_p, BIN, run_dir) == run_step.role_sets("finesse", ini_p, BIN, run_dir),
          "enforce role with a prescribed edge differs from the forward's")
    ini_r = variant_case(study, os.path.join(ROOT, "pipeline", "cases", "texas-healthy", "case.ini"),
                         os.path.join(case_dir, "realefc.ini"),
                         {("pipeline", "enforce_free_edge_curve"): "yes", ("case", "systolic_free_edge"): "fe.mrk.json"})
    info = subprocess.run([os.path.join(ROOT, "pipeline", "case-info"), ini_r], capture_output=True, text=True)
    check(info.stdout.split()[5:] == ["enforce"], "case-info, real case with enforce_free_edge_curve: %s" % info.stdout)
    enf = run_step.role_sets("enforce", ini_r, BIN, run_dir)
    fin = run_step.role_sets("finesse", ini_r, BIN, run_dir)
    check(enf[:2] == ["--free-edge", os.path.join(run_dir, "free_edge.vtkhdf")] and "--free-edge" not in fin,
          "real case, enforce_free_edge_curve: enforce %s, forward %s" % (enf, fin))


def main():
    for s in ("forward", "synth", "loft", "bldm", "strain", "render", "report", "settings"):
        if not os.access(os.path.join(BIN, "finesse-" + s), os.X_OK):
            print("SKIP test_pipeline: %s/finesse-%s not built" % (BIN, s))
            print("RESULT 0 0 1")
            return 0
    tmp = tempfile.mkdtemp(prefix="finesse-pipe-")
    try:
        cases = os.path.join(tmp, "cases")
        runs = os.path.join(tmp, "runs")
        os.makedirs(os.path.join(cases, "tiny"))
        with open(os.path.join(cases, "tiny", "case.ini"), "w") as f:
            f.write(TINY)
        case = os.path.join(cases, "tiny")
        check_runtime_variants(tmp)
        check_free_edge_curve_chain(tmp)
        r = make(runs, "CASE=" + case)
        if not check(r.returncode == 0, "make CASE=tiny failed:\n" + r.stdout[-2000:] + r.stderr[-2000:]):
            print("FAIL: " + failures[0])
            print("RESULT 0 1 0")
            return 1
        d = os.path.join(runs, "tiny")
        # summary.json keys (issue 7's Done-when list) and consistency with the stage outputs.
        s = json.load(open(os.path.join(d, "summary.json")))
        for k in ("median", "q25", "q75"):
            check(isinstance(s["bldm"][k], float), "summary bldm.%s missing" % k)
        for k in ("median_abs", "within_0.03"):
            check(isinstance(s["strain_error"][k], float), "summary strain_error.%s missing" % k)
        b = json.load(open(os.path.join(d, "bldm.json")))
        check(s["bldm"]["median"] == b["bldm"]["median"], "summary bldm.median differs from bldm.json")
        check(s["bldm"].get("target_covered") == b["areas"]["target_covered"]
              and isinstance(s["bldm"].get("area_fe_over_target"), float),
              "summary bldm.target_covered / area_fe_over_target missing or not bldm.json's")
        e = json.load(open(os.path.join(d, "strain.json")))
        check(s["strain_error"]["median_abs"] == e["error"]["median_abs"], "strain_error.median_abs differs")
        check(s["status"] == "ok", "status %r" % s["status"])
        check(s["enforce"] in ("done", "not available"), "enforce %r" % s.get("enforce"))
        walls = s["wall_s"]
        for k in ("total", "forward", "forward_truth", "bldm", "strain"):
            check(isinstance(walls.get(k), float) and walls[k] >= 0, "wall_s.%s missing" % k)
        parts = sum(v for k, v in walls.items() if k != "total")
        check(abs(walls["total"] - parts) <= 1e-9 * max(1.0, parts), "wall_s.total is not the sum of the steps")
        for f in ("e1.png", "bldm.png"):
            check(os.path.getsize(os.path.join(d, f)) > 1000, "%s missing or empty" % f)
        check(s.get("warnings") == [] or s.get("enforcement", {}).get("al_converged") is False,
              "warnings %r on a converged run" % s.get("warnings"))
        # an enforcement whose augmentations did not converge: status ok, said in warnings
        if s["enforce"] == "done":
            w = os.path.join(runs, "tiny-warn")
            shutil.copytree(d, w)
            sj = json.load(open(os.path.join(w, "strain.json")))
            sj["upstream"]["enforce"]["al_converged"] = False
            sj["upstream"]["enforce"]["al_stop"] = "max_augmentations reached"
            faces = sj["upstream"]["enforce"]["faces_enforced"]
            sj["upstream"]["enforce"]["points_without_hit"] = 2 * faces + 1  # just over half of 4 per face
            json.dump(sj, open(os.path.join(w, "strain.json"), "w"))
            bj = json.load(open(os.path.join(w, "bldm.json")))
            bj["areas"]["target_covered"] = 0.6  # 60 % of the target within 0.5 mm
            json.dump(bj, open(os.path.join(w, "bldm.json"), "w"))
            r = subprocess.run(["pipeline/summary", w, "--name", "tiny-warn", "--kind", "real", "--enforce", "yes",
                                "--result", "enforced", "-o", os.path.join(w, "summary.json")],
                               capture_output=True, text=True, env=clean_env())
            sw = json.load(open(os.path.join(w, "summary.json"))) if r.returncode == 0 else {}
            check(sw.get("status") == "ok" and sw.get("warnings") ==
                  ["augmented Lagrangian not converged (max_augmentations reached)",
                   "%d of %d enforced points found no target within the search radius" % (2 * faces + 1, 4 * faces),
                   "the result covers only 60 % of the target's area within 0.5 mm"]
                  and "warning:" in r.stdout,
                  "AL not converged: status %r, warnings %r, output %r" % (sw.get("status"), sw.get("warnings"),
                                                                         r.stdout + r.stderr))
            shutil.rmtree(w)
        # make -q: up to date after the run.
        check(make(runs, "-q", "CASE=" + case).returncode == 0, "make -q: not up to date after a run")
        # A newer FINESSE forward result redoes exactly the steps after it.
        os.utime(os.path.join(d, "forward.vtkhdf"))
        n = steps_run(make(runs, "-n", "CASE=" + case).stdout)
        want = {"bldm", "strain", "render_e1", "render_bldm"}
        if s["enforce"] == "done":
            want.add("enforce")
        check(set(n) == want, "after touching forward.vtkhdf make would run %s, expected %s" % (n, sorted(want)))
        # A newer target redoes bldm and what follows, not the forward runs or strain.
        r = make(runs, "CASE=" + case)
        os.utime(os.path.join(d, "target.vtk"))
        n = steps_run(make(runs, "-n", "CASE=" + case).stdout)
        want = {"bldm", "render_bldm"} | ({"enforce", "strain", "render_e1"} if s["enforce"] == "done" else set())
        check(set(n) == want, "after touching target.vtk make would run %s, expected %s" % (n, sorted(want)))
        make(runs, "CASE=" + case)
        # A newer case file redoes the whole chain.
        os.utime(os.path.join(case, "case.ini"))
        n = steps_run(make(runs, "-n", "CASE=" + case).stdout)
        check({"synth", "forward_truth", "forward", "bldm"} <= set(n), "after touching case.ini: %s" % n)

        # Nightly: the tiny case (already up to date), a second one and a broken one.
        shutil.copytree(case, os.path.join(cases, "tiny2"))
        os.makedirs(os.path.join(cases, "broken"))
        with open(os.path.join(cases, "broken", "case.ini"), "w") as f:
            f.write(TINY.replace("radius = 10 mm", "radius = -3 mm"))
        env = clean_env(OMP_NUM_THREADS="1", PIPE_STAGE_DEPS="no")
        r = subprocess.run([os.path.join(ROOT, "pipeline", "nightly"), cases, "-j", "2", "--runs", runs,
                            "--bin", BIN, "--build", BUILD], capture_output=True, text=True, env=env)
        check(r.returncode == 1, "nightly with a broken case: exit status %d, expected 1" % r.returncode)
        rows = {row["case"]: row for row in csv.DictReader(open(os.path.join(runs, "nightly", "summary.csv")))}
        check(set(rows) == {"tiny", "tiny2", "broken"}, "nightly rows %s" % sorted(rows))
        check(rows.get("tiny", {}).get("status") == "ok" and rows.get("tiny2", {}).get("status") == "ok",
              "nightly: the good cases did not finish")
        br = rows.get("broken", {})
        check(br.get("status") == "failed" and br.get("failed_step") == "synth" and "radius" in br.get("reason", ""),
              "nightly: broken case row %s" % br)
        check(float(rows["tiny"]["bldm_median"]) == s["bldm"]["median"], "nightly BLDM differs from summary")
        check(float(rows["tiny"]["target_covered"]) == s["bldm"]["target_covered"],
              "nightly target_covered differs from summary")
        md = open(os.path.join(runs, "nightly", "summary.md")).read()
        check("**failed**" in md and "e1.png" in md, "summary.md lacks the failure or the thumbnails")
        check(br.get("wall_s", "") != "" and float(br["wall_s"]) >= 0.0, "nightly: no wall time for the failed case")
        page = open(os.path.join(runs, "nightly", "summary.html")).read()
        check('class="failed"' in page and "radius" in page and '<img src="' in page,
              "summary.html lacks the failed row, its reason or the thumbnails")

        # A step over its time limit is killed and fails with a "timed out" reason.
        slow = os.path.join(tmp, "slow")
        r = subprocess.run([os.path.join(ROOT, "pipeline", "run-step"), "--case-dir", slow, "--step", "nap",
                            "--timeout", "0.5", "--", "sleep", "20"], capture_output=True, text=True)
        fj = json.load(open(os.path.join(slow, "failed.json"))) if os.path.exists(os.path.join(slow, "failed.json")) else {}
        check(r.returncode == 124 and "timed out" in fj.get("reason", "") and fj.get("wall_s", 99) < 10,
              "run-step --timeout: exit %d, failed.json %s" % (r.returncode, fj))

        # Two failed steps of one case are both in failed.json; a later success of one
        # leaves the other.
        rs = [os.path.join(ROOT, "pipeline", "run-step"), "--case-dir", slow, "--step"]
        subprocess.run(rs + ["other", "--", "sh", "-c", "echo 'error: other broke'; exit 3"], capture_output=True)
        fj = json.load(open(os.path.join(slow, "failed.json")))
        check(fj.get("step") == "other" and [o.get("step") for o in fj.get("others", [])] == ["nap"],
              "failed.json after two failures: %s" % fj)
        subprocess.run(rs + ["other", "--", "true"], capture_output=True)
        fj = json.load(open(os.path.join(slow, "failed.json")))
        check(fj.get("step") == "nap" and "timed out" in fj.get("reason", "") and not fj.get("others"),
              "failed.json after the second step succeeded: %s" % fj)

        # A study shares the truth (and the FINESSE forward run) between variants that read
        # the same settings for it: pressure changes the FINESSE forward run, not the truth.
        if os.access(os.path.join(BIN, "finesse-enforce"), os.X_OK):
            srun = os.path.join(tmp, "study")
            r = subprocess.run([os.path.join(ROOT, "pipeline", "study"), "pressure", "--cases", case, "--runs", srun,
                                "-j", "2", "--bin", BIN, "--build", BUILD, "--samples", "2",
                                "--set", "material.c0 = 0.11 MPa; mesh.element_size=4.5 mm"],
                               capture_output=True, text=True, env=env)
            check(r.returncode == 0, "study pressure failed:\n" + r.stdout[-1500:] + r.stderr[-1500:])
            v = [os.path.join(srun, "study-pressure", "tiny-pressure-%d" % k) for k in range(2)]
            # --set changes every variant's case file (truth included) before the study's keys.
            study = load_script("study")
            for d in v:
                ini = os.path.join(srun, "study-pressure", "cases", os.path.basename(d), "case.ini")
                lines = open(ini).readlines() if os.path.exists(ini) else []
                check(study.ini_get(lines, "material", "c0") == "0.11 MPa" and
                      study.ini_get(lines, "mesh", "element_size") == "4.5 mm",
                      "study --set: %s lacks c0 0.11 MPa / element_size 4.5 mm" % ini)
            # A truth that fails (one Newton iteration per step, no step below 0.5) fails
            # once: the variants sharing it are left out of the study's last make
            # instead of running it again, and the study exits non-zero.
            frun = os.path.join(tmp, "study-fail")
            r3 = subprocess.run([os.path.join(ROOT, "pipeline", "study"), "pressure", "--cases", case, "--runs", frun,
                                 "-j", "2", "--bin", BIN, "--build", BUILD, "--samples", "2",
                                 "--set", "mesh.element_size=4.5 mm; solver.max_iterations=1; "
                                 "solver.static_min_step=0.5"], capture_output=True, text=True, env=env)
            runs_of_truth = r3.stdout.count("TRUTH   " + os.path.join(frun, "study-pressure", "tiny-pressure-0"))
            check(r3.returncode != 0 and r3.stdout.count("left out: its truth or forward run failed") == 2
                  and runs_of_truth == 1,
                  "study with a failing truth: exit %d, truth run %d times, stdout %s" % (
                      r3.returncode, runs_of_truth, r3.stdout[-1500:]))
            r2 = subprocess.run([os.path.join(ROOT, "pipeline", "study"), "pressure", "--cases", case, "--runs", srun,
                                 "--set", "c0 = 1"], capture_output=True, text=True, env=env)
            check(r2.returncode == 2 and "SECTION.KEY=VALUE" in r2.stderr, "study --set without a section: %d %s"
                  % (r2.returncode, r2.stderr))

            def log_of(d, step):
                path = os.path.join(d, "logs", step + ".log")
                return open(path).read() if os.path.exists(path) else ""
            check("copied from" in log_of(v[1], "forward_truth") and "copied from" not in log_of(v[0], "forward_truth"),
                  "study: the truth of the second pressure sample was not shared")
            check("copied from" not in log_of(v[1], "forward"), "study: forward runs at different pressures shared")
            sums = [json.load(open(os.path.join(d, "summary.json"))) for d in v if os.path.exists(os.path.join(d, "summary.json"))]
            check(len(sums) == 2 and all(x.get("study", {}).get("name") == "pressure" for x in sums) and
                  sums[0]["settings"]["loads.pressure"] != sums[1]["settings"]["loads.pressure"],
                  "study: summaries missing or without their sample")
            check(os.path.exists(os.path.join(srun, "study-pressure", "report", "study.png")), "study: no study.png")

        # finesse-report CSV from hand-made summaries (expected values written here).
        rep = os.path.join(tmp, "rep")
        os.makedirs(rep)
        made = []
        for i in range(4):
            m = {"case": "A" if i < 2 else "B", "kind": "tc1", "status": "ok", "enforce": "not available",
                 "bldm": {"median": 0.5 + i, "q25": 0.25 + i, "q75": 0.75 + i,
                          "regions": {"belly": {"median": 0.1 * i}}},
                 "strain_error": {"median_abs": 0.01 * (i + 1), "within_0.03": 0.9 - 0.1 * i},
                 "wall_s": {"total": 10.0 * (i + 1), "forward": 2.0 * i, "bldm": 0.5, "strain": 0.25},
                 "settings": {"material.c0": 0.05 * (i + 1)}, "study": {"name": "c0", "label": "v%d" % i}}
            if i == 3:
                m["wall_s"]["enforce"] = 1.5
            p = os.path.join(rep, "s%d.json" % i)
            json.dump(m, open(p, "w"))
            made.append((p, m))
        r = subprocess.run([os.path.join(BIN, "finesse-report")] + [p for p, _ in made] +
                           ["-o", os.path.join(rep, "out"), "--param", "material.c0", "--param-scale", "1000", "-q"],
                           capture_output=True, text=True)
        check(r.returncode == 0, "finesse-report failed: " + r.stderr)
        out = list(csv.DictReader(open(os.path.join(rep, "out", "report.csv"))))
        check(len(out) == 4, "report.csv has %d rows" % len(out))
        for (p, m), row in zip(made, out):
            check(row["case"] == m["case"], "report case")
            check(abs(float(row["param"]) - 1000 * m["settings"]["material.c0"]) < 1e-9, "report param %s" % row["param"])
            check(abs(float(row["bldm_median_mm"]) - m["bldm"]["median"]) < 1e-12, "report bldm median")
            check(abs(float(row["bldm_q75_mm"]) - m["bldm"]["q75"]) < 1e-12, "report bldm q75")
            check(abs(float(row["belly_bldm_median_mm"]) - m["bldm"]["regions"]["belly"]["median"]) < 1e-12, "belly")
            check(abs(float(row["strain_within_0.03"]) - m["strain_error"]["within_0.03"]) < 1e-12, "within")
            check(abs(float(row["wall_total_s"]) - m["wall_s"]["total"]) < 1e-12, "wall total")
            check(abs(float(row["wall_metrics_s"]) - 0.75) < 1e-12, "wall metrics = bldm + strain")
            check(row["wall_enforce_s"] == ("1.5" if m["wall_s"].get("enforce") else ""),
                  "a missing value is an empty field, not NaN")
            check(abs(float(row["wall_finesse_s"]) - m["wall_s"]["forward"] - m["wall_s"].get("enforce", 0.0)) < 1e-12,
                  "wall_finesse_s is forward + enforce")
            check(row["label"] == m["study"]["label"], "report label %r" % row["label"])
        for f in ("error_vs_time.png", "strain_vs_time.png", "study.png", "study_strain.png"):
            check(os.path.exists(os.path.join(rep, "out", f)), "report %s missing" % f)
        r = subprocess.run([os.path.join(BIN, "finesse-report"), made[0][0], "-o", os.path.join(rep, "bad"),
                            "--param", "material.c0", "--param-ticks", "0.05=low;high"], capture_output=True, text=True)
        check(r.returncode != 0 and "--param-ticks" in r.stderr, "bad --param-ticks accepted: " + r.stderr)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    for f in failures:
        print("FAIL: " + f)
    print("RESULT %d %d 0" % (0 if failures else 1, 1 if failures else 0))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
