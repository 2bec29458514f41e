"""safecell from Python: a digital twin of a multi-robot work cell shared with people.

    import safecell
    run = safecell.run("scenarios/paper.yaml", perception="ideal",
                       set={"operator.script[5].speed": 1.4})
    run.summary["verdict"]["result"]    # summary.json, as a dict: "PASS" / "FAIL"
    run.timeseries["t"]                 # timeseries.csv, a NumPy structured array
    run.events                          # events.csv, the same way
    run.frame()                         # timeseries.csv as a pandas DataFrame (pandas installed)
    sw = safecell.sweep("scenarios/paper.yaml", runs=20,
                        vary={"operator.script[5].speed": (0.8, 2.0)})
    sw.runs["verdict"]                  # sweep.csv, one row per run

A run and a sweep are exactly `safecell run` and `safecell sweep` (the same
C++ code, writing the same folders; docs/OUTPUTS.md names every column).
Without `out`, the folder is a temporary one that lives as long as the object.
In the arrays, a column is float64 when every field is a number; an empty
field (unknown) is NaN there, never a stand-in number, and text columns keep
"" for it.
"""

import json
import os
import tempfile

import numpy as np

from . import _safecell
from ._safecell import ScenarioError, SweepError

__version__ = _safecell.__version__
commit = _safecell.commit or None  # None: built without git

__all__ = ["run", "sweep", "Run", "Sweep", "read_table", "ScenarioError", "SweepError"]


def _yaml_value(value):
    """A Python value as the YAML text `--set` takes."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "~"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_yaml_value(v) for v in value) + "]"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _sets(values):
    if values is None:
        return []
    if isinstance(values, dict):
        return [f"{path}={_yaml_value(v)}" for path, v in values.items()]
    return list(values)  # already "PATH=VALUE" strings


def read_table(path):
    """A run folder's CSV file as a NumPy structured array (float64 or object columns)."""
    columns = _safecell.read_columns(os.fspath(path))
    rows = len(columns[0][1]) if columns else 0
    dtype = [(name, np.float64 if isinstance(col, np.ndarray) else object) for name, col in columns]
    table = np.empty(rows, dtype=dtype)
    for name, col in columns:
        table[name] = col
    return table


class _Folder:
    def __init__(self, out):
        if out is None:
            self._tmp = tempfile.TemporaryDirectory(prefix="safecell-")
            self.dir = os.path.join(self._tmp.name, "out")
        else:
            self._tmp = None
            self.dir = os.path.abspath(os.fspath(out))

    def _json(self, name):
        with open(os.path.join(self.dir, name), encoding="utf-8") as f:
            return json.load(f)


class Run(_Folder):
    """A finished run: its folder, summary.json, timeseries.csv and events.csv."""

    def __init__(self, out):
        super().__init__(out)
        self._summary = self._series = self._events = None

    @property
    def summary(self):
        if self._summary is None:
            self._summary = self._json("summary.json")
        return self._summary

    @property
    def timeseries(self):
        if self._series is None:
            self._series = read_table(os.path.join(self.dir, "timeseries.csv"))
        return self._series

    @property
    def events(self):
        if self._events is None:
            self._events = read_table(os.path.join(self.dir, "events.csv"))
        return self._events

    @property
    def verdict(self):
        return self.summary["verdict"]["result"]  # "PASS" or "FAIL"

    def frame(self):
        """timeseries.csv as a pandas DataFrame (needs pandas)."""
        try:
            import pandas
        except ImportError as e:
            raise ImportError("Run.frame() needs pandas (apt-get install python3-pandas); "
                              "Run.timeseries is the same table as a NumPy array") from e
        return pandas.DataFrame(self.timeseries)

    def __repr__(self):
        return f"<safecell.Run {self.dir}>"


class Sweep(_Folder):
    """A finished sweep: its folder, sweep.json (the definition) and sweep.csv (one row per run)."""

    def __init__(self, out, status):
        super().__init__(out)
        self.status = status  # 0: every run ran; 1: some run failed (its row's error says why)
        self._runs = None

    @property
    def spec(self):
        return self._json("sweep.json")

    @property
    def runs(self):
        if self._runs is None:
            self._runs = read_table(os.path.join(self.dir, "sweep.csv"))
        return self._runs

    def run(self, index):
        """Run `index`'s folder (its timeseries only when the sweep kept them)."""
        r = Run(os.path.join(self.dir, "runs", f"{index:04d}"))
        return r

    def __repr__(self):
        return f"<safecell.Sweep {self.dir}: {len(self.runs)} runs>"


def run(scenario, *, perception=None, set=None, seed=None, duration=None, out=None):
    """Runs `scenario` (a YAML file) headless to its end, as `safecell run`.

    perception: "ideal" or "watchers" (default: the scenario's); set: a dict
    {path: value} or a list of "PATH=VALUE" (as --set); seed, duration (s);
    out: the run's folder (default: a temporary one). Raises ScenarioError
    (a ValueError) on bad input, naming the file, the field and the fix.
    """
    r = Run(out)
    _safecell.run(os.fspath(scenario), r.dir, _sets(set), perception, seed, duration)
    return r


def sweep(scenario, *, runs, vary=None, set=None, perception=None, seed=1, jobs=0, duration=None,
          design="uniform", out=None):
    """Runs a Monte Carlo sweep of `scenario`, as `safecell sweep`.

    vary: {path: (lo, hi)} (integers when both ends are ints) or a list of
    "PATH=LO:HI"; jobs: threads (0: every core); design: "uniform" or "lhs".
    """
    if isinstance(vary, dict):
        vary = [f"{path}={lo}:{hi}" for path, (lo, hi) in vary.items()]
    s = Sweep(out, 0)
    s.status = _safecell.sweep(os.fspath(scenario), s.dir, runs, list(vary or []), _sets(set), perception, seed,
                               jobs, duration, design)
    return s
