"""Bad input of every kind through the command line, one table row each: the command, its documented exit
status and a fragment of its one-line message. Every row asserts exactly one line on stderr, no traceback,
the exit status, and that every file present before the command is still there, unchanged.

A row may make places read-only for its command (``read_only``; a private mount namespace when running as
root, whom permissions do not stop, else the permission bits), set or unset environment variables (``env``,
None unsets), or send SIGINT once a file appears (``interrupt_when``). Rows for further kinds of bad input
are appended to ``ROWS`` the same way; two runs started together to one output are tests/test_outputs.py's.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

import sphbench

EXIT_OK, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 2, 130
CHECKOUT = Path(sphbench.__file__).resolve().parent.parent
LONG = "a" * 300


@dataclass(frozen=True)
class Row:
    kind: str                      # what is wrong (README's table of bad input)
    argv: tuple                    # sphbench's arguments; {tmp}, {ro}, {long} are filled in
    status: int                    # the documented exit status
    fragment: str                  # a piece of the one line on stderr
    read_only: tuple = ()          # places made read-only for the command ({tmp}, {home}, {checkout} filled in)
    env: dict = field(default_factory=dict)
    interrupt_when: str = ""       # SIGINT once this file exists (the run is then past its first checkpoint)

    def __str__(self):
        return self.kind


SLOW_RUN = ("run", "hydrostatic", "--dx", "0.1", "--t-end", "5", "--no-progress")

ROWS = [
    # values
    Row("dx too small to fit in memory", ("run", "dambreak", "--dx", "1e-5"), EXIT_BAD_INPUT,
        "more memory than the"),
    Row("dx whose particle count overflows", ("run", "dambreak", "--dx", "1e-300"), EXIT_BAD_INPUT,
        "particle count overflows"),
    Row("dt above the CFL bound", ("run", "hydrostatic", "--set", "dt=1"), EXIT_BAD_INPUT,
        "above 2, the limit of --cfl"),
    Row("CFL above its bound", ("run", "hydrostatic", "--cfl", "3"), EXIT_BAD_INPUT, "--cfl must be in (0, 2]"),
    Row("unparsable sweep value", ("sweep", "hydrostatic", "--param", "dx=abc", "--dry-run"), EXIT_BAD_INPUT,
        "'dx': cannot parse 'abc'"),
    Row("a sweep value a rung replaces", ("sweep", "hydrostatic", "--set", "dx=nan", "--dry-run"), EXIT_BAD_INPUT,
        "'dx' must be a finite number > 0"),
    Row("NaN value", ("run", "hydrostatic", "--set", "dx=nan"), EXIT_BAD_INPUT, "'dx' must be a finite number > 0"),
    Row("a parameter given twice", ("run", "hydrostatic", "--set", "dx=nan", "--dx", "0.1"), EXIT_BAD_INPUT,
        "--set dx=nan and --dx both give dx"),
    # places that cannot be written
    Row("read-only result (score)", ("score", "{ro}/h.h5"), EXIT_BAD_INPUT, "score: cannot write to",
        read_only=("{ro}",)),
    Row("read-only folder (plot)", ("plot", "{ro}/h.h5"), EXIT_BAD_INPUT, "--out (default: beside the file)",
        read_only=("{ro}",)),
    Row("read-only folder (export)", ("export", "{ro}/h.h5"), EXIT_BAD_INPUT, "cannot write to {ro}/h",
        read_only=("{ro}",)),
    Row("read-only --out (export)", ("export", "{tmp}/h.h5", "--out", "{ro}/csv"), EXIT_BAD_INPUT,
        "--out: cannot write to {ro}/csv", read_only=("{ro}",)),
    Row("read-only folder (export --xdmf)", ("export", "{ro}/h.h5", "--xdmf", "--out", "{tmp}/csv"), EXIT_BAD_INPUT,
        "--xdmf: cannot write to {ro}", read_only=("{ro}",)),
    Row("read-only --external", ("export", "{tmp}/h.h5", "--external", "{ro}/ext"), EXIT_BAD_INPUT,
        "--external: cannot write to {ro}/ext", read_only=("{ro}",)),
    Row("read-only --out (run)", ("run", "hydrostatic", "--out", "{ro}/x.h5"), EXIT_BAD_INPUT,
        "--out: cannot write to {ro}/x.h5", read_only=("{ro}",)),
    Row("read-only --results (sweep)", ("sweep", "hydrostatic", "--results", "{ro}/store"), EXIT_BAD_INPUT,
        "--results: cannot write to {ro}/store", read_only=("{ro}",)),
    Row("read-only --results (stability)", ("stability", "hydrostatic", "--results", "{ro}/store"),
        EXIT_BAD_INPUT, "--results: cannot write to {ro}/store", read_only=("{ro}",)),
    Row("read-only --out (report)", ("report", "--results", "{tmp}/store", "--out", "{ro}/report"), EXIT_BAD_INPUT,
        "--out: cannot write to {ro}/report", read_only=("{ro}",)),
    Row("read-only working folder (report's default --out)", ("report", "--results", "{tmp}/store"),
        EXIT_BAD_INPUT, "--out: cannot write to results/report", read_only=("{tmp}",)),
    Row("no writable cache folder", ("list",), EXIT_OK, "no writable folder for compiled kernels",
        read_only=("{home}", "{checkout}", "/tmp", "/var/tmp"),
        env={"HOME": "{home}", "XDG_CACHE_HOME": None, "TMPDIR": None, "NUMBA_CACHE_DIR": None}),
    # places of the wrong kind
    Row("a file as --results (sweep)", ("sweep", "hydrostatic", "--results", "{tmp}/afile"), EXIT_BAD_INPUT,
        "--results: {tmp}/afile is a file"),
    Row("a file as --results (stability)", ("stability", "hydrostatic", "--results", "{tmp}/afile"),
        EXIT_BAD_INPUT, "--results: {tmp}/afile is a file"),
    Row("a file as --out (plot)", ("plot", "{tmp}/h.h5", "--out", "{tmp}/afile"), EXIT_BAD_INPUT,
        "--out: {tmp}/afile is a file; expected a folder"),
    Row("a file as --out (export)", ("export", "{tmp}/h.h5", "--out", "{tmp}/afile"), EXIT_BAD_INPUT,
        "--out: {tmp}/afile is a file; expected a folder"),
    Row("a file as --out (ladder)", ("run", "hydrostatic", "--ladder", "ci", "--out", "{tmp}/afile"), EXIT_BAD_INPUT,
        "--out: {tmp}/afile is a file; expected a folder"),
    Row("a folder as --out (run)", ("run", "hydrostatic", "--out", "{tmp}/store"), EXIT_BAD_INPUT,
        "--out: {tmp}/store is a folder; expected a file"),
    Row("a result without a suffix (plot)", ("plot", "{tmp}/nosuffix"), EXIT_BAD_INPUT, "has no suffix"),
    Row("a result without a suffix (export)", ("export", "{tmp}/nosuffix"), EXIT_BAD_INPUT, "has no suffix"),
    Row("a name too long (run --out)", ("run", "hydrostatic", "--out", "{tmp}/{long}.h5"), EXIT_BAD_INPUT,
        "is 303 characters; this file system allows"),
    Row("a folder name too long (plot --out)", ("plot", "{tmp}/h.h5", "--out", "{tmp}/{long}/plots"),
        EXIT_BAD_INPUT, "is 300 characters; this file system allows"),
    # schedulers
    Row("no scheduler at the address", ("sweep", "hydrostatic", "--results", "{tmp}/s", "--scheduler",
                                        "tcp://127.0.0.1:1"), EXIT_BAD_INPUT, "no scheduler answers there"),
    Row("a scheduler address that is not one", ("sweep", "hydrostatic", "--results", "{tmp}/s", "--scheduler",
                                                "not a url"), EXIT_BAD_INPUT, "expected an address such as tcp://"),
    # files that cannot be read as what they claim to be
    Row("a result cut short (score)", ("score", "{tmp}/cut.h5"), EXIT_BAD_INPUT, "cut.h5: cannot open HDF5 file"),
    Row("a configuration that is not UTF-8", ("run", "--config", "{tmp}/latin.toml"), EXIT_BAD_INPUT,
        "not UTF-8 text (line 2: byte 26 is 0xe9)"),
    Row("a broken line inside sweeps.jsonl (report)", ("report", "--results", "{tmp}/badlog", "--out", "{tmp}/rep"),
        EXIT_BAD_INPUT, "sweeps.jsonl line 1: not valid JSON"),
    Row("inf in another code's series", ("score", "hydrostatic", "--external", "{tmp}/extinf"), EXIT_BAD_INPUT,
        "is inf; values must be finite or NaN"),
    # outputs that would replace what is not this run's
    Row("a result named as its companion", ("run", "hydrostatic", "--out", "{tmp}/r.xdmf"), EXIT_BAD_INPUT,
        "a result file is named *.h5 or *.hdf5"),
    Row("--overwrite onto a file that is no result", ("run", "hydrostatic", "--out", "{tmp}/precious.h5",
                                                       "--overwrite"), EXIT_BAD_INPUT, "is not a sphbench result"),
    Row("--overwrite onto a symbolic link", ("run", "hydrostatic", "--out", "{tmp}/link.h5", "--overwrite"),
        EXIT_BAD_INPUT, "is a symbolic link"),
    Row("an export into another code's folder", ("export", "{tmp}/h.h5", "--external", "{tmp}/foreign"),
        EXIT_BAD_INPUT, "which no sphbench export wrote"),
    # interruptions
    Row("Ctrl-C during a run", (*SLOW_RUN, "--out", "{tmp}/int.h5"), EXIT_INTERRUPTED,
        "checkpoint: {tmp}/int.h5.checkpoint; rerun the same command to resume",
        interrupt_when="{tmp}/int.h5.checkpoint"),
]


@pytest.fixture(scope="session")
def result_file(tmp_path_factory):
    """A small finished result (hydrostatic, 100 particles, to t = 0.05 s)."""
    from sphbench.cases import get_case
    from sphbench.workflow.scored import run_scored
    case = get_case("hydrostatic")
    path = tmp_path_factory.mktemp("result") / "h.h5"
    run_scored(case, case.resolve({"dx": 0.1, "t_end": 0.05}), path, progress=False)
    return path


@pytest.fixture(scope="session")
def exported_file(result_file, tmp_path_factory):
    """That result exported as another code's folder (``export --external``)."""
    from sphbench import cli
    folder = tmp_path_factory.mktemp("exported") / "ext"
    assert cli.main(["export", str(result_file), "--external", str(folder)]) == 0
    return folder


@pytest.fixture
def world(tmp_path, result_file, exported_file):
    """The places the rows name: a result beside a folder of its own, a store, a plain file, a result named
    without a suffix, a home folder."""
    ro = tmp_path / "ro"
    ro.mkdir()
    for target in (tmp_path / "h.h5", ro / "h.h5", tmp_path / "nosuffix", tmp_path / "store" / "hydrostatic" / "h.h5"):
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(result_file, target)
    (tmp_path / "afile").write_text("a file where a folder belongs\n")
    (tmp_path / "home").mkdir()
    data = result_file.read_bytes()
    (tmp_path / "cut.h5").write_bytes(data[:len(data) // 2])            # an interrupted copy
    (tmp_path / "latin.toml").write_bytes('case = "hydrostatic"\n# caf\xe9\n'.encode("latin-1"))
    (tmp_path / "badlog" / "hydrostatic").mkdir(parents=True)                  # a store whose log is broken
    shutil.copyfile(result_file, tmp_path / "badlog" / "hydrostatic" / "h.h5")
    (tmp_path / "badlog" / "sweeps.jsonl").write_text('{"case": "hydro\n')   # (a whole line: not torn)
    (tmp_path / "precious.h5").write_text("a user's notes, not a result\n")
    (tmp_path / "link.h5").symlink_to(tmp_path / "h.h5")
    (tmp_path / "foreign").mkdir()                                     # another code's folder
    (tmp_path / "foreign" / "manifest.toml").write_text('case = "dambreak"\n')
    (tmp_path / "foreign" / "H1.csv").write_text("time_s,H1 [m]\n0.0,0.0\n")
    shutil.copytree(exported_file, tmp_path / "extinf")
    series = tmp_path / "extinf" / "left_wall_force.csv"
    lines = series.read_text().splitlines()
    row = next(i for i, line in enumerate(lines) if line[:1].isdigit()) + 3
    lines[row] = ",".join([lines[row].split(",")[0], "inf", *lines[row].split(",")[2:]])
    series.write_text("\n".join(lines) + "\n")
    return {"tmp": str(tmp_path), "ro": str(ro), "home": str(tmp_path / "home"), "checkout": str(CHECKOUT),
            "long": LONG}


def _namespace_available() -> bool:
    if not hasattr(os, "geteuid") or os.geteuid() != 0 or shutil.which("unshare") is None:
        return False
    return subprocess.run(["unshare", "-m", "true"], capture_output=True).returncode == 0


NAMESPACE = _namespace_available()
# binds each place onto itself read-only in a private mount namespace, enters the working folder again (the
# old one is the writable mount underneath), then runs the command
READ_ONLY_MOUNTS = ('while [ "$1" != -- ]; do mount --bind "$1" "$1" && mount -o remount,bind,ro "$1" || exit 97; '
                    'shift; done; shift; cd "$PWD" && exec "$@"')


def _command(row, places):
    command = [sys.executable, "-m", "sphbench.cli", *(a.format(**places) for a in row.argv)]
    read_only = [p.format(**places) for p in row.read_only]
    if not read_only:
        return command, []
    if NAMESPACE:
        return ["unshare", "-m", "sh", "-c", READ_ONLY_MOUNTS, "sh", *read_only, "--", *command], []
    if os.geteuid() == 0 or any(not str(p).startswith(places["tmp"]) for p in read_only):
        pytest.skip("read-only places need a private mount namespace here (root, or places outside the test's)")
    for p in read_only:
        os.chmod(p, 0o555)
    return command, read_only


def _files(root: Path) -> dict:
    return {p: hashlib.sha256(p.read_bytes()).hexdigest() for p in root.rglob("*") if p.is_file()}


def _run(row, places):
    command, chmodded = _command(row, places)
    env = {**os.environ, "PYTHONPATH": str(CHECKOUT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    for key, value in row.env.items():
        if value is None:
            env.pop(key, None)
        else:
            env[key] = value.format(**places)
    try:
        proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                                cwd=places["tmp"])
        if row.interrupt_when:
            trigger = Path(row.interrupt_when.format(**places))
            deadline = time.monotonic() + 600
            while not trigger.exists() and proc.poll() is None and time.monotonic() < deadline:
                time.sleep(0.05)
            assert proc.poll() is None, "the run ended before it could be interrupted"
            proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=600)
    finally:
        for p in chmodded:
            os.chmod(p, 0o755)
    return proc.returncode, out, err


@pytest.mark.parametrize("row", ROWS, ids=str)
def test_bad_input_is_one_line_its_exit_status_and_loses_no_file(row, world, tmp_path):
    before = _files(tmp_path)
    status, _, err = _run(row, world)
    lines = err.strip().splitlines()
    assert "Traceback" not in err, err
    assert len(lines) == 1, err
    assert row.fragment.format(**world) in lines[0], err
    assert status == row.status, err
    after = _files(tmp_path)
    lost = [str(p) for p, digest in before.items() if after.get(p) != digest]
    assert not lost, f"changed or removed: {lost}"


def test_an_interrupted_run_resumes_to_the_bits_of_an_uninterrupted_one(world, tmp_path):
    """SIGINT mid-run, the same command again: the result equals a run never interrupted, bit for bit."""
    from sphbench.run.result import RunResult
    row = next(r for r in ROWS if r.interrupt_when)
    status, _, err = _run(row, world)
    assert status == EXIT_INTERRUPTED, err
    checkpoint = tmp_path / "int.h5.checkpoint"
    assert checkpoint.exists() and not (tmp_path / "int.h5").exists()
    resumed = subprocess.run([sys.executable, "-m", "sphbench.cli", *SLOW_RUN, "--out", str(tmp_path / "int.h5")],
                             capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert resumed.returncode == 0, resumed.stderr
    assert not checkpoint.exists()
    whole = subprocess.run([sys.executable, "-m", "sphbench.cli", *SLOW_RUN, "--out", str(tmp_path / "whole.h5")],
                           capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert whole.returncode == 0, whole.stderr
    a, b = RunResult.read(tmp_path / "int.h5"), RunResult.read(tmp_path / "whole.h5")
    assert a.solver["resumed_at"] > 0 and b.solver["resumed_at"] is None
    assert a.steps == b.steps
    for key in ("x", "y", "u", "v", "rho", "id"):
        np.testing.assert_array_equal(a.final_state[key], b.final_state[key])
    for name, series in b.probes.items():
        np.testing.assert_array_equal(a.probes[name].values, series.values)
