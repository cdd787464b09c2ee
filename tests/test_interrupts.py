"""SIGINT and SIGKILL at seeded instants of `wbc run` and `wbc sweep`, during the writes
too: never a corrupt or mixed output set, Ctrl-C ends with a message and exit 130, and a
rerun of the interrupted sweep gives the uninterrupted sweep's envelope.json.
"""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from wbc.config.scenario import load_scenario
from wbc.runner.run import run_scenario

REPO = Path(__file__).resolve().parents[1]
SEED = 18
TEMPORARY_PREFIX = ".wbc-partial-"
"""The names of files being written (wbc.runner.outputs.TEMPORARY_PREFIX)."""
RUN_INSTANTS = 12
SWEEP_INSTANTS = 8
PYTHON_START_S = 0.3
"""The earliest instant signalled [s]: before wbc's code runs (10-30 ms here, longer on a
loaded machine) a Ctrl-C is Python's own, with its traceback."""

SCENARIO = """\
name: {name}
duration: {duration}
pushes:
  - {{body: {body}, force: {force}, start: 0.1, duration: 0.1}}
"""

SWEEP = f"""\
base: {REPO}/scenarios/sweeps/paper_stance_base.yaml
duration: 0.3
directions: [0.0, 90.0]
push: {{body: pelvis, start: 0.1, duration: 0.1}}
impulse: {{upper: 40.0, resolution: 20.0}}
variants:
  - {{name: balance-closed-form, stepping: false, distribution: closed-form}}
"""


def wbc(*args: str) -> list[str]:
    return [sys.executable, "-m", "wbc.cli", *args, "--no-progress"]


def start(command: list[str], cwd: Path) -> subprocess.Popen:
    """`command` in a session of its own (a signal reaches its workers too)."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    return subprocess.Popen(
        command,
        cwd=cwd,
        env=env,
        start_new_session=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def writing(out: Path, marker: str, had_marker: bool) -> bool:
    """Whether a set is being written in `out`: a temporary file, or the marker it had
    removed."""
    if not out.is_dir():
        return False
    names = [p.name for p in out.iterdir()]
    removed = had_marker and marker not in names
    return removed or any(n.startswith(TEMPORARY_PREFIX) for n in names)


def interrupt(
    proc: subprocess.Popen, rng: random.Random, lifetime: float, out: Path, marker: str, k: int
) -> tuple[int, str, str]:
    """Signal `proc` at the k-th instant: SIGINT for k = 0, 1 mod 4, else SIGKILL; even k at
    a seeded instant of its lifetime, odd k a seeded instant after its writes began."""
    sig = signal.SIGINT if k % 4 < 2 else signal.SIGKILL
    began = time.monotonic()
    had_marker = (out / marker).exists()
    if k % 2 == 0:
        time.sleep(rng.uniform(PYTHON_START_S, lifetime))
    else:
        delay = rng.uniform(0.0, 0.3)
        while proc.poll() is None and time.monotonic() - began < 120:
            if writing(out, marker, had_marker):
                time.sleep(delay)
                break
            time.sleep(0.003)
    if proc.poll() is None:
        os.killpg(proc.pid, sig)
    stdout, stderr = proc.communicate(timeout=120)
    return sig, stdout, stderr


def check_exit(sig: int, proc: subprocess.Popen, stdout: str, stderr: str) -> None:
    """Exit 130 and a message after SIGINT, unless the command had done its work (its last
    line printed) when the signal came."""
    assert "Traceback" not in stderr, stderr
    if proc.returncode == 0:
        assert "results in" in stdout, (stdout, stderr)
    elif sig == signal.SIGINT:
        assert proc.returncode == 130, (proc.returncode, stderr)
        assert "interrupted" in stderr, stderr
    else:
        assert proc.returncode == -signal.SIGKILL, (proc.returncode, stderr)


def reference_runs(tmp_path: Path) -> dict[str, dict]:
    """The two scenarios' files, and their complete outputs written in process."""
    runs = {}
    for name, duration, body, force in (
        ("old", 0.3, "torso", "[40.0, 0.0, 0.0]"),
        ("new", 2.0, "pelvis", "[0.0, -30.0, 0.0]"),
    ):
        path = tmp_path / f"{name}.yaml"
        path.write_text(SCENARIO.format(name=name, duration=duration, body=body, force=force))
        out = tmp_path / f"reference-{name}"
        run_scenario(load_scenario(path), tmp_path, out)
        log = dict(np.load(out / "log.npz"))
        runs[name] = {"path": path, "out": out, "log": log}
    return runs


def check_run_set(out: Path, runs: dict[str, dict]) -> str:
    """The state of a run directory: 'complete <name>' or 'incomplete'; AssertionError
    for a corrupt file or a mixed set."""
    names = {p.name for p in out.iterdir() if not p.name.startswith(TEMPORARY_PREFIX)}
    assert names <= {"summary.json", "log.npz", "timing.npz", "plot.png"}, names
    if "summary.json" not in names:
        for name in names & {"log.npz", "timing.npz"}:
            np.load(out / name)  # whole, whichever run wrote it
        return "incomplete"
    summary = json.loads((out / "summary.json").read_text())
    reference = runs[summary["scenario"]]
    assert names == {"summary.json", "log.npz", "timing.npz", "plot.png"}, names
    log = np.load(out / "log.npz")
    ticks = summary["ticks"]
    assert set(log.files) == set(reference["log"])
    for key, values in reference["log"].items():  # this run's log, up to its last tick
        np.testing.assert_array_equal(log[key], values[:ticks], err_msg=key)
    assert np.load(out / "timing.npz")["controller_tick_us"].shape == (ticks,)
    assert (out / "plot.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    if summary["scenario"] == "old":
        old = reference["out"]
        for name in ("log.npz", "plot.png", "summary.json"):
            assert (out / name).read_bytes() == (old / name).read_bytes(), name
    return f"complete {summary['scenario']}"


def test_run_interrupted_at_any_instant_leaves_a_complete_set_or_none(tmp_path: Path):
    """A rerun into a directory holding another run's complete set, signalled at seeded
    instants: the directory holds the old set, the new one (whole, or up to the tick
    Ctrl-C stopped it at), or no summary; every file present is whole."""
    runs = reference_runs(tmp_path)
    rng = random.Random(SEED)
    began = time.monotonic()
    out = tmp_path / "timed"
    finished = subprocess.run(
        wbc("run", str(runs["new"]["path"]), "--out", str(out)),
        env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
        capture_output=True,
        text=True,
        timeout=120,
    )
    lifetime = time.monotonic() - began
    assert finished.returncode == 0, finished.stderr
    assert check_run_set(out, runs) == "complete new"
    states = []
    for k in range(RUN_INSTANTS):
        out = tmp_path / f"out{k}"
        out.mkdir()
        for path in runs["old"]["out"].iterdir():
            (out / path.name).write_bytes(path.read_bytes())
        proc = start(wbc("run", str(runs["new"]["path"]), "--out", str(out)), tmp_path)
        sig, stdout, stderr = interrupt(proc, rng, lifetime, out, "summary.json", k)
        check_exit(sig, proc, stdout, stderr)
        states.append(check_run_set(out, runs))
    assert len(states) == RUN_INSTANTS
    assert {"incomplete", "complete old"} & set(states), states  # some hit before the end


def check_sweep_set(out: Path, reference: dict[str, dict], envelope: bytes) -> str:
    """The state of a sweep directory; AssertionError for a corrupt file, a mixed set or a
    cached outcome that is not the uninterrupted sweep's."""
    lines = (out / "runs.jsonl").read_text().splitlines() if (out / "runs.jsonl").exists() else []
    for n, line in enumerate(lines):
        try:
            record = json.loads(line)
        except json.JSONDecodeError:
            assert n == len(lines) - 1, "a torn line that is not the last"
            continue
        expected = reference[record["key"]]
        assert {k: record[k] for k in ("recovered", "fallen", "steps", "error")} == {
            k: expected[k] for k in ("recovered", "fallen", "steps", "error")
        }
    if not (out / "envelope.json").exists():
        return "incomplete"
    env = json.loads((out / "envelope.json").read_text())
    for name in ("envelope.md", "timing.json"):
        assert (out / name).read_text().endswith("\n"), name
    assert (out / "envelope.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    if env["complete"]:
        assert (out / "envelope.json").read_bytes() == envelope
    return "complete" if env["complete"] else "partial"


@pytest.mark.parametrize("workers", ["1"])
def test_sweep_interrupted_at_any_instant_resumes_to_the_same_envelope(
    workers: str, tmp_path: Path
):
    path = tmp_path / "tiny.yaml"
    path.write_text(SWEEP)
    command = ["sweep", str(path), "--workers", workers]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    began = time.monotonic()
    full = subprocess.run(
        wbc(*command, "--out", str(tmp_path / "full")),
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
    )
    lifetime = time.monotonic() - began
    assert full.returncode == 0, full.stderr
    envelope = (tmp_path / "full" / "envelope.json").read_bytes()
    reference = {
        record["key"]: record
        for record in map(json.loads, (tmp_path / "full" / "runs.jsonl").read_text().splitlines())
    }
    rng = random.Random(SEED + 1)
    out = tmp_path / "resumed"
    states = []
    for k in range(SWEEP_INSTANTS):
        proc = start(wbc(*command, "--out", str(out)), tmp_path)
        sig, stdout, stderr = interrupt(proc, rng, lifetime, out, "envelope.json", k)
        check_exit(sig, proc, stdout, stderr)
        states.append(check_sweep_set(out, reference, envelope))
    again = subprocess.run(
        wbc(*command, "--out", str(out)), capture_output=True, text=True, timeout=300, env=env
    )
    assert again.returncode == 0, again.stderr
    assert (out / "envelope.json").read_bytes() == envelope
    assert check_sweep_set(out, reference, envelope) == "complete"
    assert len(states) == SWEEP_INSTANTS


def test_a_ctrl_c_python_drops_in_a_c_callback_is_sent_again():
    """Python drops a KeyboardInterrupt raised in a ctypes callback (numba loading its
    cache): the CLI's hook sends SIGINT again, and it arrives in the main thread."""
    from types import SimpleNamespace

    from wbc.cli import _redeliver_lost_interrupts

    others = []
    hook = _redeliver_lost_interrupts(others.append)
    hook(SimpleNamespace(exc_type=ValueError))
    assert len(others) == 1  # anything else goes to the default hook
    with pytest.raises(KeyboardInterrupt):
        hook(SimpleNamespace(exc_type=KeyboardInterrupt))
        time.sleep(5.0)


def _interrupt_the_plant_after(monkeypatch, after_s: float) -> None:
    """MuJoCo's step raises KeyboardInterrupt (a Ctrl-C) once the plant is past `after_s`."""
    from wbc.plant.mujoco_plant import MujocoPlant

    step = MujocoPlant.step

    def interrupted(self, n_substeps):
        if self.data.time > after_s:
            raise KeyboardInterrupt
        step(self, n_substeps)

    monkeypatch.setattr(MujocoPlant, "step", interrupted)


def test_ctrl_c_in_the_tick_loop_keeps_the_log_and_exits_130(tmp_path: Path, monkeypatch):
    from typer.testing import CliRunner

    from wbc.cli import app

    _interrupt_the_plant_after(monkeypatch, 0.0995)  # after the tick at t = 0.1 s
    scenario = tmp_path / "s.yaml"
    scenario.write_text("duration: 0.3\n")
    out = tmp_path / "o"
    result = CliRunner().invoke(app, ["run", str(scenario), "--out", str(out), "--no-progress"])
    assert result.exit_code == 130, result.output
    assert f"run stopped: interrupted at t = 0.100 s (log kept in {out})" in result.output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["ticks"] == 101 and summary["recovered"] is False  # ticks 0 to 100
    assert np.load(out / "log.npz")["t"].shape == (101,)


def test_the_temporary_prefix_is_the_writers():
    from wbc.runner import outputs

    assert outputs.TEMPORARY_PREFIX == TEMPORARY_PREFIX


def test_ctrl_c_in_a_comparison_stops_it(tmp_path: Path, monkeypatch):
    """The first run keeps its log; the second does not start; no compare.md."""
    from typer.testing import CliRunner

    from wbc.cli import app

    _interrupt_the_plant_after(monkeypatch, 0.0495)  # after the tick at t = 0.05 s
    scenario = tmp_path / "s.yaml"
    scenario.write_text("duration: 0.3\n")
    out = tmp_path / "o"
    result = CliRunner().invoke(app, ["compare", str(scenario), "--out", str(out)])
    assert result.exit_code == 130, result.output
    assert "interrupted" in result.output
    first = json.loads((out / "closed-form" / "summary.json").read_text())
    assert first["error"] == "interrupted at t = 0.050 s" and first["ticks"] == 51
    assert sorted(p.name for p in out.iterdir()) == ["closed-form"]


LOAD_INTERRUPTED = """\
import importlib, os, signal, sys
import wbc.cli as cli
real = importlib.import_module
def signalled(name, *args):  # Ctrl-C just as the QP solvers' C extensions load
    if name == "wbc.distribution.qp":
        os.kill(os.getpid(), signal.SIGINT)
    return real(name, *args)
importlib.import_module = signalled
try:
    cli.load_libraries()
except KeyboardInterrupt:
    importlib.import_module = real
    from proxsuite import proxqp
    solver = proxqp.dense.QP(2, 0, 0)
    print("raised after", "wbc.distribution.qp" in sys.modules, solver is not None)
"""


def test_a_ctrl_c_while_the_libraries_load_waits_for_them():
    """SIGINT while the QP solvers' C extensions are imported: the import completes, the
    KeyboardInterrupt comes after it, and the solvers can be used: the process does not
    abort (a nanobind extension whose initialisation was cut short cannot be imported
    again; a `wbc run` signalled there died of SIGABRT, not exit 130)."""
    done = subprocess.run(
        [sys.executable, "-c", LOAD_INTERRUPTED],
        env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["raised", "after", "True", "True"], done.stdout
