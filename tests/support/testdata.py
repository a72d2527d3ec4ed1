"""Test data as the tests see it: tests/data/ first (what the repository may
carry), then ../shared/data/ beside the checkout (what it may not: the
Bandai-Namco and SFU clips). A file in neither skips the test that needs it,
with one line saying which file and why; see tests/data/PROVENANCE.md."""
import os
import pathlib
import unittest

_HERE = pathlib.Path(__file__).resolve().parent
SOURCE = pathlib.Path(os.environ.get("GAITLIFT_SOURCE_DIR", _HERE.parent.parent))
REPO_DATA = SOURCE / "tests" / "data"
SHARED_DATA = pathlib.Path(os.environ.get("GAITLIFT_SHARED_DATA", SOURCE.parent / "shared" / "data"))


class DataPath(os.PathLike):
    """A path relative to the data roots, resolved when it is used (str(),
    open(), a pathlib method): the first root that holds it, else SkipTest."""

    def __init__(self, relative=""):
        self.relative = pathlib.PurePosixPath(relative)

    def __truediv__(self, name):
        return DataPath(self.relative / str(name))

    def find(self):
        """The real path, or None when neither root holds it."""
        for root in (REPO_DATA, SHARED_DATA):
            p = root / self.relative
            if p.exists():
                return p
        return None

    def path(self):
        p = self.find()
        if p is None:
            raise unittest.SkipTest(f"{self.relative}: not in tests/data (not redistributable) and "
                                    f"{SHARED_DATA} is absent")
        return p

    def __fspath__(self):
        return str(self.path())

    def __str__(self):
        return self.__fspath__()

    def __repr__(self):
        return f"DataPath({str(self.relative)!r})"

    def __getattr__(self, name):  # .name, .exists(), .glob(), .read_text(), ...
        return getattr(self.path(), name)


DATA = DataPath()
MOCAP = DATA / "mocap"
