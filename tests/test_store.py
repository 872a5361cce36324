"""A results store lists only what it verified: checksums, corrupt files rerun and named, the sweeps' log when
interrupted; stability limits changed; and export --external's folders, never written over."""

import json
import os
import shutil
import signal

import h5py
import pytest

from sphbench.campaign import sweep
from sphbench.campaign.store import ResultStore
from sphbench.campaign.sweep import plan, run_sweep
from sphbench.cases import get_case
from sphbench.cli import main
from sphbench.run import checksum
from sphbench.run.result import RunResult

QUICK = ["t_end=0.05"]


def _quiet(*_):
    pass


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """A store of the tank's three ci rungs (copied by each test)."""
    root = tmp_path_factory.mktemp("store") / "store"
    jobs = plan(get_case("hydrostatic"), ResultStore(root), "ci", params=QUICK)
    assert run_sweep(jobs, log=_quiet)["ran"] == 3
    return root


@pytest.fixture
def store(built, tmp_path):
    root = tmp_path / "store"
    shutil.copytree(built, root)
    return root


def _jobs(root):
    return plan(get_case("hydrostatic"), ResultStore(root), "ci", params=QUICK)


def _cut(path):
    size = path.stat().st_size
    with open(path, "r+b") as fh:
        fh.truncate(size // 2)


def _dry_run(root, capsys):
    assert main(["sweep", "hydrostatic", "--param", QUICK[0], "--results", str(root), "--dry-run"]) == 0
    return [line.split()[0] for line in capsys.readouterr().out.splitlines()]


def test_every_file_carries_a_checksum_that_sha256sum_reads(store):
    for job in _jobs(store):
        digest, name = checksum.sidecar(job.path).read_text().split()
        assert name == job.path.name and digest == checksum.digest(job.path)


@pytest.mark.parametrize("legacy", [False, True])
def test_a_file_cut_short_is_corrupt_rerun_and_named(store, capsys, monkeypatch, legacy):
    """A file truncated to half (with its checksum, or in a store made before checksums) is 'corrupt' in the
    dry run, left out of the report with its name (one line, and on the page), and rerun by the sweep."""
    jobs = _jobs(store)
    if legacy:
        for job in jobs:
            checksum.sidecar(job.path).unlink()
    _cut(jobs[1].path)
    assert _dry_run(store, capsys) == ["done", "corrupt", "done"]
    if legacy:   # a store without checksums: the files that read in full are checksummed on the way
        assert [checksum.sidecar(j.path).is_file() for j in jobs] == [True, False, True]
    out = store.parent / "report"
    assert main(["report", "--results", str(store), "--out", str(out)]) == 0
    err = [line for line in capsys.readouterr().err.splitlines() if "left out" in line]
    assert len(err) == 1 and str(jobs[1].path) in err[0] and "corrupt" in err[0]
    page = (out / "hydrostatic.md").read_text()
    assert "2 runs in the store" in page and str(jobs[1].path) in page
    ran, real = [], sweep.run_job
    monkeypatch.setattr(sweep, "run_job", lambda *a: ran.append(a[2]) or real(*a))
    summary = run_sweep(jobs, log=_quiet)
    assert summary["ran"] == 1 and ran == [str(jobs[1].path)]
    assert _dry_run(store, capsys) == ["done"] * 3
    RunResult.read(jobs[1].path)


def test_a_changed_file_fails_its_checksum(store):
    path = _jobs(store)[0].path
    data = bytearray(path.read_bytes())
    data[-1] ^= 0xFF   # one flipped bit that HDF5 may not notice
    path.write_bytes(bytes(data))
    state, why = ResultStore.status(path)
    assert state == "corrupt" and "checksum" in why


def test_score_renews_a_stored_files_checksum(store):
    """``score`` rewrites a file's metrics: its checksum follows, so the file stays listed as done."""
    path = _jobs(store)[0].path
    with h5py.File(path, "r+") as f:   # scores to be replaced
        f.attrs["metrics"] = "[]"
    checksum.record(path)
    before = checksum.recorded(path)
    assert main(["score", str(path)]) == 0
    assert checksum.recorded(path) != before and ResultStore.status(path)[0] == "done"


def test_a_stability_limit_that_does_not_match_its_checksum_is_refused(tmp_path, capsys):
    """A limit carries its checksum; a value changed that still reads as a limit is refused in one line naming
    the file (a stability limit is not rerun by a sweep: it is never read wrong in silence)."""
    from sphbench.campaign.stability import StabilityLimit, StabilityProbe, save_limit
    probes = [StabilityProbe(1.0, True, 3), StabilityProbe(1.5, False, 2, "NaN")]
    path = save_limit(tmp_path, StabilityLimit("hydrostatic", {}, 1.0, 1.5, probes))
    assert checksum.sidecar(path).read_text().split() == [checksum.digest(path), path.name]
    out = ["report", "--results", str(tmp_path), "--out", str(tmp_path / "report")]
    assert main(out) == 0
    path.write_text(path.read_text().replace('"low": 1.0', '"low": 1.2'))
    capsys.readouterr()
    assert main(out) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and str(path) in err and "checksum" in err


# ------------------------------------------------------------------------------------------ sweeps' log
@pytest.mark.parametrize("how", ["ctrl-c", "sigterm"])
def test_an_interrupted_sweep_still_logs_its_line(tmp_path, monkeypatch, how):
    jobs = plan(get_case("hydrostatic"), ResultStore(tmp_path), "ci", params=QUICK)
    real, calls = sweep.run_job, []

    def killed_after_one(*args):
        if calls:
            if how == "ctrl-c":
                raise KeyboardInterrupt
            os.kill(os.getpid(), signal.SIGTERM)
        calls.append(args)
        return real(*args)

    monkeypatch.setattr(sweep, "run_job", killed_after_one)
    with pytest.raises(KeyboardInterrupt if how == "ctrl-c" else SystemExit):
        run_sweep(jobs, log=_quiet)
    rows = [json.loads(line) for line in (tmp_path / "sweeps.jsonl").read_text().splitlines()]
    assert len(rows) == 1 and rows[0]["interrupted"] is True and rows[0]["ran"] == 1
    assert not list(tmp_path.rglob(".*"))   # no temporary file, no claim left


# ------------------------------------------------------------------------------------- export --external
def test_export_external_never_writes_over_another_codes_folder(store, tmp_path, capsys):
    """Another code's folder is refused, with --overwrite too, and stays as it was; this result's own export
    is replaced (what the new one does not write removed); another result's export only with --overwrite,
    which keeps the files no export wrote."""
    first, second = (str(job.path) for job in _jobs(store)[:2])
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "manifest.toml").write_text('case = "hydrostatic"\n[code]\nname = "MySPH"\n')
    (foreign / "pressure.csv").write_text("time_s,p [Pa]\n0,1\n")
    for extra in ([], ["--overwrite"]):
        assert main(["export", first, "--external", str(foreign), *extra]) == 2
        err = capsys.readouterr().err
        assert "no sphbench export wrote" in err and len(err.strip().splitlines()) == 1
    assert (foreign / "manifest.toml").read_text() == 'case = "hydrostatic"\n[code]\nname = "MySPH"\n'
    assert (foreign / "pressure.csv").read_text() == "time_s,p [Pa]\n0,1\n"
    assert sorted(p.name for p in foreign.iterdir()) == ["manifest.toml", "pressure.csv"]

    mine = tmp_path / "mine"
    assert main(["export", first, "--external", str(mine)]) == 0
    head = (mine / "manifest.toml").read_text().splitlines(keepends=True)[0]
    (mine / "old_probe.csv").write_text(head + "time_s\n0\n")   # as an earlier export of it wrote
    assert main(["export", first, "--external", str(mine)]) == 0
    assert not (mine / "old_probe.csv").exists()
    capsys.readouterr()
    assert main(["export", second, "--external", str(mine)]) == 2
    assert "export of another result" in capsys.readouterr().err
    (mine / "notes.txt").write_text("mine")
    assert main(["export", first, "--external", str(mine)]) == 2 and (mine / "notes.txt").read_text() == "mine"
    assert main(["export", second, "--external", str(mine), "--overwrite"]) == 0
    assert (mine / "notes.txt").read_text() == "mine"
    assert main(["score", "hydrostatic", "--external", str(mine)]) == 0
    linked = tmp_path / "linked"   # a link at a name the export writes: not followed, even with --overwrite
    linked.mkdir()
    (linked / "manifest.toml").symlink_to(foreign / "manifest.toml")
    assert main(["export", first, "--external", str(linked), "--overwrite"]) == 2
    assert (foreign / "manifest.toml").read_text() == 'case = "hydrostatic"\n[code]\nname = "MySPH"\n'


def test_sigterm_to_a_sweep_s_process_stops_its_workers_runs_with_their_checkpoints(tmp_path):
    """A scheduler's kill reaches the sweep's own process only: it passes the signal on, so the workers' runs
    stop after their step, each with its checkpoint (resumed by the next sweep), instead of running to their
    end while the sweep waits."""
    import subprocess
    import sys
    import time
    store = tmp_path / "store"
    cmd = [sys.executable, "-m", "sphbench", "sweep", "hydrostatic", "--ladder", "ci", "--rungs", "2",
           "--set", "t_end=200", "--jobs", "2", "--results", str(store)]
    # its own session: a failure below kills the sweep and its workers whole, leaving no run behind
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
                            env={**os.environ, "NUMBA_NUM_THREADS": "1"})
    try:
        deadline = time.time() + 240
        while len(list(store.rglob("*.checkpoint"))) < 2 and time.time() < deadline:   # both runs under way
            time.sleep(0.5)
        assert len(list(store.rglob("*.checkpoint"))) == 2
        proc.send_signal(signal.SIGTERM)
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 128 + signal.SIGTERM, err
    # the runs (minutes each) did not run on to their end: no result, their checkpoints kept
    assert not list(store.rglob("*.h5")) and len(list(store.rglob("*.checkpoint"))) == 2
    row = json.loads((store / "sweeps.jsonl").read_text().splitlines()[-1])
    assert row["interrupted"] is True and row["ran"] == 0
