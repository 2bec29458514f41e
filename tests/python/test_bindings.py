"""`import safecell`: the bindings run what `safecell run` and `safecell sweep`
run, and hand back the run folder's files as Python objects, exactly.

CTest runs this with PYTHONPATH=BUILD/python, SAFECELL_SOURCE_DIR and
SAFECELL_BINARY (tests/CMakeLists.txt).
"""

import csv
import math
import os
import subprocess
import sys

import numpy as np
import pytest

import safecell

SOURCE = os.environ["SAFECELL_SOURCE_DIR"]
BINARY = os.environ["SAFECELL_BINARY"]
PAPER = os.path.join(SOURCE, "scenarios", "paper.yaml")
SPEED = {"operator.script[5].speed": 1.4}


def read_csv_text(path):
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    return rows[0], [r for r in rows[1:] if r]


def as_float(field):
    return math.nan if field == "" else float(field)


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("py") / "run"
    return safecell.run(PAPER, perception="ideal", set=SPEED, duration=8.0, out=out)


def test_summary_is_the_runs_summary_json(paper_run):
    s = paper_run.summary
    assert s["scenario"] == "paper"
    assert paper_run.verdict == s["verdict"]["result"]
    assert paper_run.verdict in ("PASS", "FAIL")
    assert s["duration_s"] == pytest.approx(8.0)
    assert s["perception"]["mode"] == "ideal"


def test_timeseries_equals_the_csv_bit_for_bit(paper_run):
    header, rows = read_csv_text(os.path.join(paper_run.dir, "timeseries.csv"))
    ts = paper_run.timeseries
    assert list(ts.dtype.names) == header
    assert len(ts) == len(rows) > 500  # logged at 100 Hz
    for c, name in enumerate(header):
        column = ts[name]
        if column.dtype == np.float64:
            expected = np.array([as_float(r[c]) if c < len(r) else math.nan for r in rows], dtype=np.float64)
            # The same bits: NaN exactly where the CSV says unknown, every number equal.
            assert np.array_equal(np.isnan(column), np.isnan(expected)), name
            finite = ~np.isnan(expected)
            assert np.array_equal(column[finite].view(np.uint64), expected[finite].view(np.uint64)), name
        else:
            assert list(column) == [r[c] if c < len(r) else "" for r in rows], name
    assert ts["t"].dtype == np.float64 and ts["f"].dtype == np.float64 and ts["clr_human"].dtype == np.float64
    assert ts["state"].dtype == object and set(ts["state"]) <= {"nominal", "scaling", "impedance", "avoidance",
                                                                "failsafe", "standstill"}


def test_python_run_equals_the_command_line_run(paper_run, tmp_path):
    out = tmp_path / "cli"
    subprocess.run([BINARY, "run", PAPER, "--perception", "ideal", "--set", "operator.script[5].speed=1.4",
                    "--duration", "8", "--out", str(out)], check=True, capture_output=True)
    for name in ("timeseries.csv", "events.csv"):
        with open(out / name, "rb") as a, open(os.path.join(paper_run.dir, name), "rb") as b:
            assert a.read() == b.read(), name


def test_set_changes_the_run(paper_run, tmp_path):
    other = safecell.run(PAPER, perception="ideal", set={"operator.script[5].speed": 0.9}, duration=8.0,
                         out=tmp_path / "slow")
    with open(os.path.join(other.dir, "scenario.resolved.yaml"), encoding="utf-8") as f:
        slow = f.read()
    with open(os.path.join(paper_run.dir, "scenario.resolved.yaml"), encoding="utf-8") as f:
        fast = f.read()
    assert slow != fast


def test_events_are_a_table(paper_run):
    ev = paper_run.events
    assert {"t", "kind", "detail"} <= set(ev.dtype.names)
    assert ev["t"].dtype == np.float64
    assert np.all(np.diff(ev["t"]) >= 0)
    header, rows = read_csv_text(os.path.join(paper_run.dir, "events.csv"))
    assert list(ev["kind"]) == [r[header.index("kind")] for r in rows]


def test_a_temporary_folder_lives_with_the_object():
    r = safecell.run(PAPER, perception="ideal", duration=1.0)
    path = r.dir
    assert os.path.isfile(os.path.join(path, "summary.json"))
    del r
    assert not os.path.exists(path)


def test_bad_input_names_the_file_and_the_field(tmp_path):
    with pytest.raises(safecell.ScenarioError, match="no_such.yaml"):
        safecell.run(tmp_path / "no_such.yaml")
    with pytest.raises(ValueError, match="no_such_key"):
        safecell.run(PAPER, set={"operator.no_such_key": 1}, duration=1.0)
    with pytest.raises(ValueError, match="perception"):
        safecell.run(PAPER, perception="telepathy", duration=1.0)


def test_frame_is_the_timeseries_or_says_what_to_install(paper_run):
    try:
        import pandas  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="python3-pandas"):
            paper_run.frame()
        return
    df = paper_run.frame()
    assert list(df.columns) == list(paper_run.timeseries.dtype.names)
    assert np.array_equal(df["t"].to_numpy(), paper_run.timeseries["t"])


def test_sweep_runs_and_reads_back(tmp_path):
    sw = safecell.sweep(PAPER, runs=3, vary={"operator.script[5].speed": (0.8, 2.0)}, perception="ideal",
                        duration=3.0, seed=7, jobs=2, out=tmp_path / "sweep")
    assert sw.status == 0
    runs = sw.runs
    assert len(runs) == 3
    assert set(runs["verdict"]) <= {"PASS", "FAIL"}
    assert sw.spec["seed"] == 7 and sw.spec["vary"][0]["path"] == "operator.script[5].speed"
    speeds = runs["operator.script[5].speed"]
    assert np.all((speeds >= 0.8) & (speeds <= 2.0))
    assert sw.run(0).summary["scenario"] == "paper"


def test_sweep_refuses_a_wrong_range(tmp_path):
    with pytest.raises(ValueError):
        safecell.sweep(PAPER, runs=2, vary=["operator.script[5].speed=fast"], out=tmp_path / "bad")


def test_the_fig6_example_draws_a_png(tmp_path):
    out = tmp_path / "fig6.png"
    env = dict(os.environ, MPLBACKEND="Agg")
    subprocess.run([sys.executable, os.path.join(SOURCE, "examples", "fig6.py"), "--out", str(out)], check=True, env=env,
                   capture_output=True)
    with open(out, "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"
