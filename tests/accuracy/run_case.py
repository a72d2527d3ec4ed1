#!/usr/bin/env python3
"""The accuracy gate, one case at a time (ctest -L accuracy runs each case
of cases.json as its own test).

  run_case.py NAME          measure case NAME, fail (exit 1) when an error is over its threshold
  run_case.py --all [--check] [--solve-args "..."] [--write] [--docs FILE]
                            measure every case; --check fails when any case is over its
                            threshold (with --solve-args: would this option break the gate?);
                            --write stores new thresholds in cases.json
                            (measured x 1.06 + 1 mm, rounded up to 0.1 mm), --docs writes the
                            table of cases and thresholds (docs/accuracy.md)

A case: synth tracks from a motion capture clip (tests/data, or ../shared/data
for the clips that may not be copied: exit 77, a skip, when it is absent),
reconstruct them with the clip's own limb lengths (the truth's medians) or as
the case says, and `gaitlift eval` against the truth. Needs GAITLIFT_BIN.
"""
import argparse
import csv
import json
import math
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "support"))
from testdata import DATA  # noqa: E402

CASES = HERE / "cases.json"
SKIP = 77
BIN = os.environ.get("GAITLIFT_BIN", str(HERE.parent.parent / "build" / "src" / "cli" / "gaitlift"))
METRICS = {"mpjpe_mm": "MPJPE", "wa_mpjpe_mm": "WA-MPJPE", "pa_mpjpe_mm": "PA-MPJPE",
           "root_relative_mpjpe_mm": "root-relative MPJPE"}


def gaitlift(*args):
    p = subprocess.run([BIN, *map(str, args)], capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"gaitlift {' '.join(map(str, args))}: exit {p.returncode}: {p.stderr.strip()}")
    return p.stdout


def limb_lengths(truth):
    rows = list(csv.DictReader(open(truth)))
    def length(a, b):
        return statistics.median(math.dist([float(r[f"{a}_{c}"]) for c in "xyz"], [float(r[f"{b}_{c}"]) for c in "xyz"])
                                 for r in rows)
    return ((length("LHip", "LKnee") + length("RHip", "RKnee")) / 2,
            (length("LKnee", "LAnkle") + length("RKnee", "RAnkle")) / 2)


def measure(case, tmp, extra=()):
    """The case's errors (mm) and wall time, or None when its clip is absent."""
    clip = (DATA / case["clip"]).find()
    if clip is None:
        return None
    d = pathlib.Path(tmp)
    camera = case["camera"] if case["camera"] == "paper" else HERE / "cameras" / f"{case['camera']}.yaml"
    gaitlift("synth", clip, "--camera", camera, "-o", d / "t.csv", "--truth", d / "j.csv", "-q", *case["synth"])
    if not case["feet"]:  # Hip, knee and ankle only, as a COCO-style tracker gives.
        rows = list(csv.reader(open(d / "t.csv")))
        keep = [i for i, c in enumerate(rows[0]) if "Toe" not in c and "Heel" not in c]
        with open(d / "t.csv", "w", newline="") as f:
            csv.writer(f).writerows([[r[i] for i in keep] for r in rows])
    args = ["reconstruct", d / "t.csv", "-o", d / "e.csv", "-q", *case["solve"], *extra]
    if case["lengths"] == "known-auto":
        args += ["--camera", "auto", "--image-size", "1280x720"]
    else:
        args += ["--camera", d / "t.camera.yaml"]
    if case["lengths"] in ("known", "known-auto"):
        thigh, shank = limb_lengths(d / "j.csv")
        args += ["--thigh", f"{thigh:.5f}", "--shank", f"{shank:.5f}"]
    t0 = time.perf_counter()
    gaitlift(*args)
    seconds = time.perf_counter() - t0
    overall = json.loads(gaitlift("eval", d / "j.csv", d / "e.csv", "--json"))["overall"]
    return {k: overall[k] for k in METRICS} | {"seconds": seconds}


def threshold(measured_mm):
    return math.ceil((measured_mm * 1.06 + 1.0) * 10) / 10


def docs_table(doc, measured):
    lines = ["# The accuracy gate", "",
             "`ctest -L accuracy` (run by `scripts/test`) runs each case below as its own test: `gaitlift synth` "
             "makes tracks (1 px noise unless the case says, seed 1) of a motion capture clip seen by the case's camera, `gaitlift reconstruct` "
             "solves them (with the clip's own limb lengths, the medians of its truth, unless the case says "
             "otherwise) and `gaitlift eval` compares the result with the truth. A case fails when an error is over "
             "its threshold. The cases and thresholds live in `tests/accuracy/cases.json`; "
             "`scripts/update-accuracy` measures every case and prints what moved, and `--write` stores new "
             "thresholds (measured x 1.06 + 1 mm, rounded up to 0.1 mm) and rewrites this page. A threshold is "
             "changed only with the commit that changes the solver, and the reason in its message.", "",
             "Golden files (tests/golden) guard the file formats; this gate guards the motion. Cases on the "
             "Bandai-Namco and SFU clips (which the repository may not carry) skip when ../shared is absent.", "",
             "Cameras: `paper` is the paper's 640x480 camera (fx 922 px) placed by synth 5 m from the walk, level at "
             "1 m unless the case moves it; `studio` 640x480, fx 760; `phone` 1280x720, fx 1050 (not told to the "
             "solver: `--camera auto`). Errors in mm over hip, knee, ankle and toe (when tracked).", "",
             "| case | clip | what | synth | gated on: threshold (last measured) |", "|---|---|---|---|---|"]
    for case in doc["cases"]:
        m = measured.get(case["name"]) or {}
        gates = ", ".join(f"{METRICS[k]} {v:.1f}" + (f" ({m[k]:.1f})" if k in m else "")
                          for k, v in case["gate"].items() if v is not None)
        notes = [case["camera"]] + ([] if case["feet"] else ["no feet"]) + \
                (["no limb lengths"] if case["lengths"] == "free" else [])
        lines.append(f"| {case['name']} | {pathlib.PurePosixPath(case['clip']).stem} | {case['what']} | "
                     f"`{' '.join(case['synth'])}` ({', '.join(notes)}) | {gates} |")
    lines += ["", "## Does it catch a regression?", "",
              "`scripts/update-accuracy --check --solve-args \"--prior-tilt-deg 2.5\"` runs the gate with an option "
              "added to every reconstruct. Measured when these thresholds were set (2026-12-17), halving one "
              "prior's sigma at a time: the leg-plane tilt (5 -> 2.5 deg) fails 5 gated errors, pelvis roll "
              "(10 -> 5) 8, the hips' acceleration (3 -> 1.5 m/s^2) 5, the joints' acceleration 4, the gait-cycle "
              "prior 4, the thigh sum 5, the floor change 3, the stance width 3, the legs' splay 2, the floor "
              "height 2; halving the leg-yaw, pelvis-yaw, foot and stance-slip priors fails none (they move no case "
              "by more than its margin)."]
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("name", nargs="?")
    ap.add_argument("--all", action="store_true")
    ap.add_argument("--write", action="store_true")
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--solve-args", default="", help="options added to every case's reconstruct")
    ap.add_argument("--docs")
    a = ap.parse_args()
    doc = json.loads(CASES.read_text())
    by_name = {c["name"]: c for c in doc["cases"]}
    if not a.all:
        if a.name not in by_name:
            print(f"run_case.py: no case '{a.name}' in {CASES}", file=sys.stderr)
            return 2
        case = by_name[a.name]
        with tempfile.TemporaryDirectory(prefix="gaitlift_accuracy_") as tmp:
            m = measure(case, tmp)
        if m is None:
            print(f"{a.name}: skipped: {case['clip']} is not in tests/data (not redistributable) and "
                  f"../shared/data is absent")
            return SKIP
        failed = []
        for k, limit in case["gate"].items():
            if limit is None:
                failed.append(f"{METRICS[k]} {m[k]:.2f} mm has no threshold (scripts/update-accuracy --write)")
            elif m[k] > limit:
                failed.append(f"{METRICS[k]} {m[k]:.2f} mm is over its threshold {limit:.1f}")
        print(f"{a.name} ({case['what']}): " + ", ".join(f"{METRICS[k]} {m[k]:.2f} mm" for k in METRICS) +
              f"; reconstruct {m['seconds']:.2f} s")
        for f in failed:
            print(f"FAIL: {a.name}: {f}")
        return 1 if failed else 0
    measured, moved, failed = {}, [], []
    with tempfile.TemporaryDirectory(prefix="gaitlift_accuracy_") as tmp:
        for i, case in enumerate(doc["cases"]):
            d = pathlib.Path(tmp) / str(i)
            d.mkdir()
            m = measure(case, d, a.solve_args.split())
            if m is None:
                print(f"{case['name']}: skipped (no {case['clip']})")
                continue
            measured[case["name"]] = m
            parts = []
            for k, old in case["gate"].items():
                new = threshold(m[k])
                over = old is not None and m[k] > old
                if over:
                    failed.append(f"{case['name']} {METRICS[k]}")
                parts.append(f"{METRICS[k]} {m[k]:.2f} mm (threshold {old if old is not None else '-'}" +
                             (f" -> {new})" if a.write else ")") + (" OVER" if over else ""))
                if a.write:
                    if old != new:
                        moved.append(case["name"])
                    case["gate"][k] = new
            print(f"{case['name']}: " + ", ".join(parts) + f"; {m['seconds']:.2f} s", flush=True)
    if a.write:
        CASES.write_text(json.dumps(doc, indent=1) + "\n")
        print(f"wrote {CASES} ({len(set(moved))} cases' thresholds changed)")
    if a.docs:
        pathlib.Path(a.docs).write_text(docs_table(doc, measured))
        print(f"wrote {a.docs}")
    if a.check:
        print(f"{len(failed)} over their thresholds" + (": " + ", ".join(failed) if failed else ""))
        return 1 if failed else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
