"""Runs a gaitlift batch manifest on a dask.distributed cluster: one task per
row, each `gaitlift batch MANIFEST -o DIR --row K`, so that the outputs are
byte for byte those of `gaitlift batch` and DIR/batch_report.json has the
same rows.

    python3 -m gaitlift.dask MANIFEST.csv -o DIR [--scheduler ADDRESS | --local-workers N]

Without --scheduler a LocalCluster of N worker processes (default 2) is
started on this machine. Exit code 0 when every row converted or was skipped,
1 when any failed, 2 for bad usage or a bad manifest.
"""
import argparse
import csv
import json
import os
import subprocess
import sys

try:
    import distributed
except ImportError:  # Debian's python3-distributed when this interpreter has none of its own.
    if os.path.isdir("/usr/lib/python3/dist-packages") and "/usr/lib/python3/dist-packages" not in sys.path:
        sys.path.append("/usr/lib/python3/dist-packages")
    import distributed

from ._paths import GAITLIFT_BIN


def count_rows(manifest):
    """Data rows of a manifest as `gaitlift batch` counts them (blank lines skipped)."""
    with open(manifest, newline="", encoding="utf-8-sig") as f:
        lines = [line for line in f.read().splitlines() if line.strip()]
    if not lines:
        raise ValueError(f"{manifest}: line 1: expected a header naming the columns tracks,camera,output")
    return len(lines) - 1


def convert_row(binary, manifest, out_dir, row):
    """One row, in a worker: its entry of the batch report (a dict)."""
    p = subprocess.run([binary, "batch", manifest, "-o", out_dir, "--row", str(row), "-q"], capture_output=True,
                       text=True)
    report_path = os.path.join(out_dir, f"batch_report.row-{row}.json")
    if not os.path.exists(report_path):  # A bad manifest: the command's own message.
        return {"row": row, "status": "failed", "exit_code": p.returncode, "message": p.stderr.strip()}
    with open(report_path) as f:
        entry = json.load(f)["rows"][0]
    os.remove(report_path)
    return entry


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python3 -m gaitlift.dask", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("manifest")
    ap.add_argument("-o", "--output-dir", required=True)
    where = ap.add_mutually_exclusive_group()
    where.add_argument("--scheduler", help="address of a running dask scheduler, e.g. tcp://10.0.0.1:8786")
    where.add_argument("--local-workers", type=int, default=2, help="worker processes of a LocalCluster (default 2)")
    ap.add_argument("--binary", default=GAITLIFT_BIN, help="the gaitlift command line the workers run")
    a = ap.parse_args(argv)
    # Local workers share this folder: the paths as given, so the report reads
    # as `gaitlift batch`'s; remote ones get absolute paths.
    manifest = os.path.abspath(a.manifest) if a.scheduler else a.manifest
    out_dir = os.path.abspath(a.output_dir) if a.scheduler else a.output_dir
    try:
        rows = count_rows(manifest)
    except (OSError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    os.makedirs(out_dir, exist_ok=True)
    if a.scheduler:
        client = distributed.Client(a.scheduler)
        cluster = None
    else:
        cluster = distributed.LocalCluster(n_workers=a.local_workers, threads_per_worker=1, processes=True,
                                           dashboard_address=None)
        client = distributed.Client(cluster)
    try:
        futures = client.map(convert_row, [a.binary] * rows, [manifest] * rows, [out_dir] * rows,
                             list(range(1, rows + 1)), pure=False)
        entries = client.gather(futures)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    entries.sort(key=lambda e: e["row"])
    summary = {"rows": rows, "ok": sum(e["status"] == "ok" for e in entries),
               "failed": sum(e["status"] == "failed" for e in entries),
               "skipped": sum(e["status"] == "skipped" for e in entries)}
    report = {"manifest": a.manifest, "output_dir": a.output_dir, "rows": entries, "summary": summary}
    tmp = os.path.join(out_dir, ".batch_report.json.tmp")
    with open(tmp, "w") as f:
        f.write(json.dumps(report, indent=2) + "\n")
    os.replace(tmp, os.path.join(out_dir, "batch_report.json"))
    for e in entries:
        if e["status"] == "failed":
            print(f"error: {a.manifest}: row {e['row']} ({e.get('tracks', '')}): exit {e['exit_code']}: {e['message']}",
                  file=sys.stderr)
    print(f"gaitlift.dask: {summary['ok']} converted, {summary['skipped']} skipped, {summary['failed']} failed of "
          f"{rows} rows on {'scheduler ' + a.scheduler if a.scheduler else str(a.local_workers) + ' local workers'}; "
          f"report in {os.path.join(a.output_dir, 'batch_report.json')}")
    return 1 if summary["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())
