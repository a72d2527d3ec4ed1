#!/usr/bin/env python3
"""Runs one golden case: the pipeline command of CASE/case.json writes its
outputs into a temporary folder, and `gaitlift diff` compares each with
CASE/expected/ at the tolerances of CASE/tolerance.json.

  run_golden.py GAITLIFT CASE_DIR [--update]

--update (or GAITLIFT_UPDATE_GOLDEN=1) prints what changed and replaces the
expected files; only scripts/update-golden should pass it.
"""
import json
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile

SOURCE = pathlib.Path(__file__).resolve().parent.parent.parent


def main():
    exe, case = sys.argv[1], pathlib.Path(sys.argv[2])
    update = "--update" in sys.argv[3:] or os.environ.get("GAITLIFT_UPDATE_GOLDEN") == "1"
    spec = json.loads((case / "case.json").read_text())
    tol = json.loads((case / "tolerance.json").read_text())
    expected = case / "expected"
    failed = False
    with tempfile.TemporaryDirectory(prefix="gaitlift_golden_") as tmp:
        tmp = pathlib.Path(tmp)
        cmd = [exe] + [a.replace("{source}", str(SOURCE)) for a in spec["command"]]
        for o in spec["outputs"]:
            cmd += ["-o", str(tmp / o)]
        p = subprocess.run(cmd + ["-q"], capture_output=True, text=True)
        if p.returncode != 0:
            print(f"{case.name}: the pipeline failed ({p.returncode}): {p.stderr.strip()}")
            return 1
        for o in spec["outputs"]:
            new, old = tmp / o, expected / o
            if not old.exists():
                print(f"{case.name}/{o}: no expected file yet")
                failed = True
                continue
            d = subprocess.run([exe, "diff", str(old), str(new), "--tol-pos", str(tol["tol_pos"]),
                                "--tol-rot", str(tol["tol_rot_deg"])], capture_output=True, text=True)
            same_bytes = old.read_bytes() == new.read_bytes()
            print(f"{case.name}/{o}: {d.stdout.strip()}" + (" [byte-identical]" if same_bytes else ""))
            if d.returncode != 0:
                failed = True
        if update:
            expected.mkdir(exist_ok=True)
            for f in tmp.iterdir():
                shutil.copyfile(f, expected / f.name)
            print(f"{case.name}: expected files updated ({', '.join(sorted(f.name for f in tmp.iterdir()))})")
            return 0
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
