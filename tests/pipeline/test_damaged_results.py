"""Stored runs whose files do not read back, and metrics added to stored runs (issue 12, item 11).

A stored run whose signals file is truncated (no Parquet footer) or corrupted inside (the
footer reads, the data does not) is simulated again, with one line on stderr naming the
run; a metric added to the pipeline is computed from the stored signals of the runs that
read back, without simulating them again.
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pyarrow.parquet as pq
import pytest

from .helpers import DATA, cosim_cli

ADDED = '  - {name: peak_x, kind: max_abs, signal: "plant.x[0]"}\n'


def _pipeline(tmp_path: Path) -> Path:
    """sweep.yaml cut to its two variants (2 runs) and its first metric."""
    text = DATA.joinpath("sweep.yaml").read_text()
    text = text.replace("sweep:\n  grid: {system.components.plant.parameters.k: [1.0, 2.0, 3.0]}\n", "")
    text = text.replace("seeds: 2\n", "").replace("stop: 0.2", "stop: 0.1")
    head, _, _ = text.partition("metrics:\n")
    path = tmp_path / "sweep.yaml"
    path.write_text(head + 'metrics:\n  - {name: rms_error, kind: rms, signal: "plant.x[0]", reference: "ref.y[0]"}\n')
    return path


def _run(pipe: Path, out: Path, rc: int = 0) -> tuple[dict, list[str]]:
    proc = cosim_cli("run", str(pipe), "--out", str(out), "--json", "--no-report", "--executor", "serial",
                     check_rc=rc, timeout=180)
    return json.loads(proc.stdout), [ln for ln in proc.stderr.splitlines() if ln.strip()]


def _signals(root: Path) -> dict[str, pd.DataFrame]:
    return {p.stem: pd.read_parquet(p) for p in sorted((root / "signals").glob("*.parquet"))}


def _corrupt_inside(path: Path) -> None:
    """Overwrite the middle of the column data, keeping the footer: the metadata reads back."""
    data = bytearray(path.read_bytes())
    footer = int.from_bytes(data[-8:-4], "little") + 8
    start, end = 4, len(data) - footer  # the column chunks lie between the magic and the footer
    mid = (start + end) // 2
    data[mid - 200:mid + 200] = b"\xff" * 400
    path.write_bytes(bytes(data))


@pytest.mark.parametrize("damage", ["truncated", "corrupted inside"])
def test_metric_added_and_one_run_damaged(tmp_path, damage):
    pipe, out = _pipeline(tmp_path), tmp_path / "out"
    first, _ = _run(pipe, out)
    assert (first["runs"], first["ran"], first["failed"]) == (2, 2, 0)
    root = out / "sweep"
    before = _signals(root)
    runs = pd.read_parquet(root / "runs.parquet").set_index("variant")
    bad, good = runs.loc["soft", "run_id"], runs.loc["hard", "run_id"]
    sig = root / "signals" / f"{bad}.parquet"
    if damage == "truncated":
        sig.write_bytes(sig.read_bytes()[: sig.stat().st_size // 2])
    else:
        _corrupt_inside(sig)
        pq.read_metadata(sig)  # the footer still reads: only reading the data finds it
        with pytest.raises(Exception):
            pd.read_parquet(sig)
    pipe.write_text(pipe.read_text() + ADDED)

    again, err = _run(pipe, out)
    # the damaged run is simulated again, the other one is not; no traceback, one line
    assert (again["ran"], again["skipped"], again["failed"]) == (1, 1, 0), (again, err)
    assert len(err) == 1, err
    assert err[0].startswith(f"run {bad}: stored signals unreadable (") and err[0].endswith("), recomputing")
    after = _signals(root)
    for rid in (bad, good):  # recomputed bitwise, the stored one untouched
        pd.testing.assert_frame_equal(after[rid], before[rid], check_exact=True)
    metrics = pd.read_parquet(root / "metrics.parquet")
    assert sorted(metrics["metric"]) == ["peak_x", "peak_x", "rms_error", "rms_error"]
    peaks = metrics[metrics.metric == "peak_x"].set_index("run_id")["value"]
    for rid in (bad, good):  # the added metric, from the signals as stored now
        assert peaks[rid] == after[rid]["plant.x[0]"].abs().max()
    assert set(pd.read_parquet(root / "runs.parquet")["status"]) == {"ok"}
    # and then everything is stored: a third run simulates nothing and says nothing
    third, err = _run(pipe, out)
    assert (third["ran"], third["skipped"]) == (0, 2) and err == []


def test_added_metric_is_computed_from_stored_signals_via_the_cli(tmp_path):
    pipe, out = _pipeline(tmp_path), tmp_path / "out"
    _run(pipe, out)
    root = out / "sweep"
    stamps = {p: p.stat().st_mtime_ns for p in (root / "signals").glob("*.parquet")}
    pipe.write_text(pipe.read_text() + ADDED)
    again, err = _run(pipe, out)
    assert (again["ran"], again["skipped"]) == (0, 2) and err == []
    assert {p: p.stat().st_mtime_ns for p in stamps} == stamps  # no run was simulated and rewritten
    metrics = pd.read_parquet(root / "metrics.parquet")
    per_run = metrics.groupby("run_id")["metric"].agg(sorted).to_dict()
    assert len(per_run) == 2 and all(names == ["peak_x", "rms_error"] for names in per_run.values())
