"""Helpers for driving the gaitlift executable in tests."""
import os
import pathlib
import subprocess
import tempfile
import sys
import unittest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / "support"))
from testdata import DATA, MOCAP  # noqa: E402,F401

BIN = os.environ.get("GAITLIFT_BIN", "gaitlift")
SHARED = DATA  # tests/data, else ../shared/data (testdata.py)


def run(*args, timeout=300):
    p = subprocess.run([BIN, *map(str, args)], capture_output=True, text=True, timeout=timeout)
    return p.returncode, p.stdout, p.stderr


class CliTestCase(unittest.TestCase):
    def setUp(self):
        self._tmp = tempfile.TemporaryDirectory(prefix="gaitlift_cli_")
        self.dir = pathlib.Path(self._tmp.name)

    def tearDown(self):
        self._tmp.cleanup()

    def write(self, name, content, mode="w"):
        p = self.dir / name
        if isinstance(content, bytes):
            p.write_bytes(content)
        else:
            p.write_text(content, newline="")
        return p

    def assertBadInput(self, args, must_contain, outputs=()):
        """Exit code 2, exactly one line on stderr naming what is wrong, and
        no output file created or changed."""
        before = {}
        for o in outputs:
            o = pathlib.Path(o)
            before[o] = o.read_bytes() if o.exists() else None
        listing = sorted(os.listdir(self.dir))
        rc, out, err = run(*args)
        self.assertEqual(rc, 2, f"exit code for {args}: {rc}\nstdout: {out}\nstderr: {err}")
        lines = [l for l in err.splitlines() if l.strip()]
        self.assertEqual(len(lines), 1, f"expected one error line, got: {err!r}")
        self.assertTrue(lines[0].startswith("error: "), lines[0])
        for m in must_contain:
            self.assertIn(m, lines[0])
        for o, content in before.items():
            if content is None:
                self.assertFalse(o.exists(), f"{o} was created")
            else:
                self.assertEqual(o.read_bytes(), content, f"{o} was changed")
        self.assertEqual(sorted(os.listdir(self.dir)), listing, "files appeared or vanished")
        return lines[0]
