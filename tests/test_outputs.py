"""What ``sphbench run`` writes: result names and their companions, claims against concurrent runs, what
--overwrite may replace, ladder reruns, and what interrupted runs leave behind (sphbench.run.outputs)."""

import os
import re
import signal
import stat
import subprocess
import sys
import time

import h5py
import pytest

from sphbench.cli import EXIT_BAD_INPUT, main
from sphbench.run import outputs
from sphbench.run.result import RunResult, host_tag

BASE = ["run", "hydrostatic", "--dx", "0.1", "--t-end", "0.05", "--no-progress"]
NAME = "hydrostatic_dx-0.1_t_end-0.05.h5"   # BASE's default name


def _cli(*args, cwd=None):
    proc = subprocess.Popen([sys.executable, "-m", "sphbench.cli", *args], cwd=cwd, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    return proc


def _hidden(folder):
    return sorted(p.name for p in folder.rglob(".*"))


@pytest.fixture(scope="module")
def result_file(tmp_path_factory):
    """A small result with snapshots, copied by the tests that change it."""
    path = tmp_path_factory.mktemp("result") / "r.h5"
    assert main(BASE + ["--set", "snapshots=2", "--out", str(path)]) == 0
    return path


def _copy(src, dst):
    dst.write_bytes(src.read_bytes())
    return dst


# ------------------------------------------------------------------------------------- names, companions
def test_a_result_never_takes_its_companions_name(tmp_path, capsys, result_file):
    """--out r.xdmf (the snapshots' XDMF is named after the result) is refused in one line; an existing result
    named so gets its XDMF beside it under another name, and stays an HDF5 file."""
    out = tmp_path / "r.xdmf"
    assert main(BASE + ["--set", "snapshots=2", "--out", str(out)]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert "*.h5" in err and len(err.strip().splitlines()) == 1 and not out.exists()
    odd = _copy(result_file, tmp_path / "old.xdmf")   # made by an older version, which allowed it
    from sphbench.run.xdmf import write_xdmf
    written = write_xdmf(odd)
    assert written.name == "old.xdmf.xdmf" and h5py.is_hdf5(odd)
    with pytest.raises(ValueError, match="result file itself"):
        write_xdmf(odd, out=odd)


@pytest.mark.parametrize("name", ["precious.txt", "noext", "r.h5.checkpoint"])
def test_out_of_another_kind_is_refused_and_left_alone(tmp_path, capsys, name):
    """A configuration's ``out = "../precious.txt"`` with --overwrite replaced that file; now a result must be
    named *.h5 (or *.hdf5), whatever --overwrite says."""
    precious = tmp_path / name
    precious.write_text("keep me")
    config = tmp_path / "sub" / "run.toml"
    config.parent.mkdir()
    config.write_text(f'case = "hydrostatic"\nout = "../{name}"\n[parameters]\ndx = 0.1\nt_end = 0.05\n')
    assert main(["run", "--config", str(config), "--overwrite", "--no-progress"]) == EXIT_BAD_INPUT
    assert "*.h5" in capsys.readouterr().err and precious.read_text() == "keep me"


# ------------------------------------------------------------------------------------------- --overwrite
def test_overwrite_replaces_results_only(tmp_path, capsys, result_file):
    """--overwrite onto a symlink, a FIFO (a device node alike), a directory or a file that is not a sphbench
    result: refused in one line, and the thing is as it was."""
    target = _copy(result_file, tmp_path / "target.h5")
    link = tmp_path / "link.h5"
    link.symlink_to(target)
    fifo = tmp_path / "fifo.h5"
    os.mkfifo(fifo)
    folder = tmp_path / "dir.h5"
    folder.mkdir()
    other = tmp_path / "other.h5"
    other.write_text("not a result")
    for path, needle in ((link, "symbolic link"), (fifo, "not a regular file"), (folder, "folder"),
                         (other, "not a sphbench result")):
        code = main(BASE + ["--out", str(path), "--overwrite"])
        err = capsys.readouterr().err
        assert code == EXIT_BAD_INPUT and needle in err and len(err.strip().splitlines()) == 1, (path, err)
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode) and folder.is_dir() and other.read_text() == "not a result"
    assert main(BASE + ["--out", str(target), "--overwrite"]) == 0   # a result: replaced
    assert RunResult.read(target).parameters["t_end"] == 0.05


def test_score_writes_through_a_symlink(tmp_path, result_file):
    target = _copy(result_file, tmp_path / "target.h5")
    with h5py.File(target, "r+") as f:
        f.attrs["metrics"] = "[]"
    link = tmp_path / "link.h5"
    link.symlink_to(target)
    assert main(["score", str(link)]) == 0
    assert link.is_symlink() and RunResult.read(target).metrics   # the target has the scores, the link stays


# ---------------------------------------------------------------------------------------------- claims
def test_a_claimed_out_is_refused_and_a_claimed_default_name_is_numbered(tmp_path, capsys, monkeypatch):
    """While another run holds a path (here: this process, through another descriptor, as a second process
    would), --out onto it is refused, and a default name goes to _2."""
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "c.h5"
    held = outputs.try_claim(out)
    try:
        assert main(BASE + ["--out", str(out)]) == EXIT_BAD_INPUT
        err = capsys.readouterr().err
        assert "being written by another run" in err and str(os.getpid()) in err and not out.exists()
        held_default = outputs.try_claim(tmp_path / "results" / NAME)
        try:
            assert main(BASE) == 0
        finally:
            held_default.release()
        captured = capsys.readouterr()
        assert "being written by another run" in captured.err
        assert f"result: {os.path.join('results', NAME[:-3] + '_2.h5')}" in captured.out
    finally:
        held.release()
    assert _hidden(tmp_path) == []   # the claims' lock files are gone with them


def test_two_runs_started_together_never_share_a_result(tmp_path):
    """Two processes to one --out: one writes it, the other is refused; two with the default name: two
    files, each printed by its own run."""
    slow = ["run", "hydrostatic", "--dx", "0.1", "--t-end", "1.5", "--no-progress"]
    procs = [_cli(*slow, "--out", "c.h5", cwd=tmp_path) for _ in range(2)]
    done = [(p.wait(timeout=600), *p.communicate()) for p in procs]
    assert sorted(code for code, _, _ in done) == [0, EXIT_BAD_INPUT], done
    refused = next(err for code, _, err in done if code)
    assert "c.h5" in refused and ("being written by another run" in refused or "exists" in refused)
    RunResult.read(tmp_path / "c.h5")
    procs = [_cli(*slow, cwd=tmp_path) for _ in range(2)]
    done = [(p.wait(timeout=600), *p.communicate()) for p in procs]
    assert [code for code, _, _ in done] == [0, 0], done
    printed = sorted(re.search(r"result: (\S+)", out).group(1) for _, out, _ in done)
    stem = os.path.join("results", "hydrostatic_dx-0.1_t_end-1.5")
    assert printed == [f"{stem}.h5", f"{stem}_2.h5"]
    assert all(RunResult.read(tmp_path / p).steps > 0 for p in printed)
    assert _hidden(tmp_path) == []


def test_the_numbered_notice_comes_only_when_the_run_starts(tmp_path, capsys, monkeypatch):
    """A default name that exists is numbered; a run refused afterwards (two probes of one name: found when
    the scene is built) says nothing of a _2 file it will not write."""
    monkeypatch.chdir(tmp_path)
    assert main(BASE) == 0
    capsys.readouterr()
    probes = ["--probe", "gauge:x=0.5,name=g", "--probe", "gauge:x=0.6,name=g"]
    assert main(BASE + probes) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert "already a probe" in err and "writing" not in err and len(err.strip().splitlines()) == 1
    assert main(BASE) == 0
    assert f"{NAME} exists; writing" in capsys.readouterr().err


# ------------------------------------------------------------------------------------------------ ladder
def test_a_ladder_rerun_resumes_its_finished_rungs(tmp_path, capsys, monkeypatch):
    """``run --ladder ci`` again: the rungs already written are rescored, not run into _2 files; a rung whose
    file is missing (interrupted) runs again under its own name."""
    from sphbench.run import runner
    out = tmp_path / "ladder"
    cmd = ["run", "hydrostatic", "--ladder", "ci", "--t-end", "0.05", "--out", str(out), "--no-progress"]
    assert main(cmd) == 0
    first = sorted(p.name for p in out.glob("*.h5"))
    assert len(first) == 3
    real, ran = runner.simulate, []
    monkeypatch.setattr(runner, "simulate", lambda scene, **kw: ran.append(scene) or real(scene, **kw))
    capsys.readouterr()
    (out / first[0]).unlink()
    assert main(cmd) == 0
    said = capsys.readouterr()
    assert sorted(p.name for p in out.glob("*.h5")) == first and len(ran) == 1
    assert said.err.count("rescored, not rerun") == 2 and said.out.count("verdicts:") == 3
    # another parameter is another run: not reused
    assert main(cmd[:-1] + ["--set", "viscosity=0.01", "--no-progress"]) == 0
    assert len(ran) == 4


# ------------------------------------------------------------------------------------- interrupted runs
def test_sigterm_while_writing_leaves_nothing_hidden(tmp_path, monkeypatch):
    """A run terminated while it writes a checkpoint exits with 143, its temporary file and its claim gone."""
    from sphbench.run import checkpoint
    real = checkpoint._write_field

    def terminated(*args):
        os.kill(os.getpid(), signal.SIGTERM)
        return real(*args)

    monkeypatch.setattr(checkpoint, "_write_field", terminated)
    out = tmp_path / "k.h5"
    try:   # the time loop stops after its step (run.interrupt); outside it, the claim's handler exits
        code = main(["run", "hydrostatic", "--dx", "0.1", "--t-end", "0.5", "--out", str(out), "--no-progress"])
    except SystemExit as stop:
        code = stop.code
    assert code == 128 + signal.SIGTERM
    assert _hidden(tmp_path) == [] and not out.exists()
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL


def test_a_killed_run_from_outside_leaves_only_its_checkpoint(tmp_path):
    out = tmp_path / "k.h5"
    proc = _cli("run", "hydrostatic", "--dx", "0.1", "--t-end", "30", "--out", str(out), "--no-progress")
    checkpoint = tmp_path / "k.h5.checkpoint"
    deadline = time.time() + 300
    while not checkpoint.exists() and proc.poll() is None and time.time() < deadline:
        time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=60) == 128 + signal.SIGTERM, proc.communicate()
    assert _hidden(tmp_path) == [] and checkpoint.is_file() and not out.exists()


def test_the_next_run_removes_what_dead_runs_left(tmp_path):
    """Temporary files of dead processes, unheld locks and a checkpoint older than its result are removed;
    a live process's temporary file and a held claim are not."""
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    host = host_tag()
    stale = [tmp_path / f".k.tmp-{host}-{dead.pid}-0123abcd.h5", tmp_path / ".k.h5.lock",
             tmp_path / "done.h5.checkpoint"]
    for path in stale:
        path.write_text("left by a killed run")
    os.utime(stale[2], (1, 1))
    (tmp_path / "done.h5").write_text("a result")
    live = tmp_path / f".k.tmp-{host}-{os.getpid()}-89abcdef.h5"
    other_host = tmp_path / f".k.tmp-elsewhere-{dead.pid}-0123abcd.h5"
    for path in (live, other_host):
        path.write_text("being written")
    held = outputs.try_claim(tmp_path / "busy.h5")
    try:
        assert main(BASE + ["--out", str(tmp_path / "new.h5")]) == 0
        assert not any(p.exists() for p in stale)
        assert live.exists() and other_host.exists() and (tmp_path / ".busy.h5.lock").exists()
    finally:
        held.release()
