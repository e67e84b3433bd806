"""The counting checks the Python cross-checks share (check_dataset.py, check_uff58.py): each
check counts as passed or failed and a failure is printed; a guarded block's exception is one
failed check instead of the end of the run; the last line is `NAME: N passed, M failed`, also
when the script dies outside a guarded block, and the exit code is 1 when M > 0."""

import contextlib
import math
import sys
import traceback


def norm(v):
    """One value as plain Python: None for null and NaN (and pandas' NA and NaT), numpy scalars
    unwrapped, a list (a Python list or a numpy array, as pandas gives a list column) a tuple of
    its items and a struct (dict) a tuple of its (key, value) pairs in key order."""
    if v is None or type(v).__name__ in ("NAType", "NaTType"):
        return None
    if isinstance(v, dict):
        return tuple(sorted((k, norm(x)) for k, x in v.items()))
    if isinstance(v, (list, tuple)) or type(v).__name__ == "ndarray":
        return tuple(norm(x) for x in v)
    if hasattr(v, "item") and not isinstance(v, (str, bytes)):
        v = v.item()
    if isinstance(v, float) and math.isnan(v):
        return None
    return v


def bag(rows, columns):
    """The rows (dicts) as a sorted list of tuples of `columns`, normalised: a multiset, to
    compare what two readers or two layouts return whatever their row order."""
    return sorted((tuple(norm(r[c]) for c in columns) for r in rows), key=repr)


class Checks:
    def __init__(self, name):
        self.name = name
        self.passed = 0
        self.failed = 0
        sys.excepthook = self._crashed

    def check(self, name, cond, detail=""):
        """Counts one check; prints it when it fails. Returns the condition."""
        if cond:
            self.passed += 1
        else:
            self.failed += 1
            print(f"FAIL {name}" + (f": {detail}" if detail else ""))
        return bool(cond)

    @contextlib.contextmanager
    def guarded(self, name):
        """A block whose exception counts as one failed check instead of ending the run."""
        try:
            yield
        except Exception as e:  # noqa: BLE001 - every error is a failed check
            where = traceback.extract_tb(e.__traceback__)[-1]
            self.check(name, False, f"{type(e).__name__}: {e} (at {where.filename}:{where.lineno})")

    def summary(self):
        print(f"{self.name}: {self.passed} passed, {self.failed} failed")

    def finish(self):
        """Prints the last line and exits, 1 when a check failed."""
        self.summary()
        sys.exit(1 if self.failed else 0)

    def _crashed(self, kind, error, tb):
        """An error outside the guarded blocks: one more failure, the traceback, and the final
        line all the same (the exit code is 1)."""
        traceback.print_exception(kind, error, tb)
        self.check("the script ran to its end", False, f"{kind.__name__}: {error}")
        self.summary()
