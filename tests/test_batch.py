"""The Dask batch engine (campaigns.batch) on a cheap runner: isolation, summaries, resume."""

from __future__ import annotations

import json
import sys

import cloudpickle
import pytest

from aeroelastic_jsbsim.campaigns.batch import csv_is_complete, run_batch
from aeroelastic_jsbsim.outputs import SafeOutput, partial_path

cloudpickle.register_pickle_by_value(sys.modules[__name__])  # the workers need not import tests/


def ramp_runner(case):
    """Writes ``n`` rows of (i, -i); fails when asked."""
    path, n, fail = case
    if fail:
        raise RuntimeError(f"trim failed for {path}\nsecond line not shown")
    with SafeOutput(path) as out:
        out.write("time_s,x\n")
        for i in range(n):
            out.write(f"{i},{-i}\n")
    return {"trim": {"alpha_deg": 1.5}, "peaks": {"x": float(n - 1)}, "warnings": [f"n={n}"]}


def _cases(out, spec):
    return [(name, (str(out / f"{name}.csv"), n, fail)) for name, n, fail in spec]


def test_failure_isolated_named_and_summaries_written(tmp_path):
    spec = [("a", 3, False), ("b", 4, True), ("c", 5, False)]
    seen = []
    rep = run_batch(
        _cases(tmp_path, spec), ramp_runner, tmp_path, n_workers=2, progress=False, on_failure=seen.append
    )
    assert [r.status for r in rep.results] == ["ok", "failed", "ok"]
    assert [r.case for r in seen] == ["b"] and seen[0].error.startswith("RuntimeError: trim failed for")
    assert "second line" not in seen[0].error
    assert (tmp_path / "c.csv").read_text() == "time_s,x\n0,0\n1,-1\n2,-2\n3,-3\n4,-4\n"
    assert not (tmp_path / "b.csv").exists()
    js = json.loads((tmp_path / "summary.json").read_text())
    assert [c["case"] for c in js["cases"]] == ["a", "b", "c"]
    assert js["cases"][2]["peaks"] == {"x": 4.0} and js["cases"][2]["warnings"] == ["n=5"]
    lines = (tmp_path / "summary.csv").read_text().splitlines()
    assert lines[0] == "case,status,wall_s,error,warnings,trim_alpha_deg,peak_x"
    assert lines[3].startswith("c,ok,") and lines[3].endswith(",n=5,1.5,4")


def test_duplicate_names_and_empty_refused(tmp_path):
    with pytest.raises(ValueError, match=r"duplicate case names \['same'\]"):
        run_batch(_cases(tmp_path, [("same", 2, False), ("same", 3, False)]), ramp_runner, tmp_path)
    with pytest.raises(ValueError, match="no cases"):
        run_batch([], ramp_runner, tmp_path)
    assert list(tmp_path.iterdir()) == []  # refused before anything ran


def test_resume_skips_complete_csvs_and_reruns_partial_ones(tmp_path):
    spec = [("a", 3, False), ("b", 4, False)]
    cases = _cases(tmp_path, spec)
    run_batch(cases, ramp_runner, tmp_path, n_workers=1, progress=False)
    a_stat = (tmp_path / "a.csv").stat()
    (tmp_path / "b.csv").unlink()
    partial_path(tmp_path / "b.csv").write_text("time_s,x\n0,0\n1,")  # an interrupted case
    assert not csv_is_complete(tmp_path / "b.csv")
    rep = run_batch(cases, ramp_runner, tmp_path, n_workers=1, resume=True, progress=False)
    assert [r.status for r in rep.results] == ["skipped", "ok"]
    assert rep.results[0].peaks == {"x": 2.0}  # kept from the previous summary
    assert (tmp_path / "a.csv").stat().st_mtime_ns == a_stat.st_mtime_ns
    assert (tmp_path / "b.csv").read_text() == "time_s,x\n0,0\n1,-1\n2,-2\n3,-3\n"
    assert not partial_path(tmp_path / "b.csv").exists()
