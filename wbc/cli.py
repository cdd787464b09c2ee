"""`wbc` command line: run a scenario, compare the two distributions, sweep pushes.

Exit status: 0 when the run or sweep completed, whatever its outcome; 2 for an expected
failure (a bad or unreadable input file or field, a model MuJoCo or pinocchio cannot load,
a limit, an output directory that cannot be written), reported in one line naming the file
or field; 1 for an internal error, one line pointing at `--debug` (a run it stops keeps
its log, as a fall does); 130 when interrupted.
"""

from __future__ import annotations

import sys

try:  # Ctrl-C while the command line loads: a message, not a traceback
    import contextlib
    import json
    import os
    import signal
    import threading
    from collections.abc import Iterator
    from contextlib import contextmanager
    from pathlib import Path
    from typing import Annotated, Any

    import typer

    from wbc.config.presets import Preset
    from wbc.config.scenario import DistributionKind, ScenarioConfig, load_scenario
    from wbc.errors import WbcError
    from wbc.runner.interrupts import caused_by_interrupt
    from wbc.runner.outputs import check_writable
except KeyboardInterrupt:
    sys.stderr.write("interrupted\n")
    raise SystemExit(130) from None

EXIT_BAD_INPUT = 2
"""Exit status for an expected failure; a run that completes exits 0 whatever its outcome."""

EXIT_INTERNAL_ERROR = 1
"""Exit status for an unexpected internal error (`--debug` shows its traceback)."""

EXIT_INTERRUPTED = 130
"""Exit status after Ctrl-C (128 + SIGINT)."""

_state = {"interrupted": False, "command_line": False}
"""Whether this process stops for an interrupt (its message printed), and whether it is
the `wbc` command itself (`_WbcTyper.__call__`), not a test calling the app in process."""

REDELIVERY_DELAY_S = 0.01
"""How long after a Ctrl-C lost in a C callback it is sent again [s]."""


def _redeliver_lost_interrupts(default: Any) -> Any:
    """A `sys.unraisablehook` that sends a Ctrl-C again when Python dropped it.

    A KeyboardInterrupt raised while C code calls back into Python (numba loading its
    cached kernels through llvmlite's ctypes callback) cannot propagate: Python prints
    "Exception ignored ... KeyboardInterrupt" and goes on, and the Ctrl-C is lost. The
    hook sends SIGINT again from a timer thread, once the callback has returned.
    """

    def hook(unraisable: Any) -> None:
        if unraisable.exc_type is not None and issubclass(unraisable.exc_type, KeyboardInterrupt):
            timer = threading.Timer(REDELIVERY_DELAY_S, _interrupt_again)
            timer.daemon = True
            timer.start()
            return
        default(unraisable)

    return hook


def _interrupt_again() -> None:
    """SIGINT to this process, unless it already stops for an interrupt."""
    if not _state["interrupted"]:
        os.kill(os.getpid(), signal.SIGINT)


class _WbcTyper(typer.Typer):
    """typer's app whose Ctrl-C outside a command (while parsing the arguments) also ends
    with a message and exit 130, whose Ctrl-C lost in a C callback is sent again
    (`_redeliver_lost_interrupts`), and that ignores a Ctrl-C once the command is over:
    the interpreter's shutdown would otherwise die of it, after a complete run."""

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        _state["command_line"] = True
        sys.unraisablehook = _redeliver_lost_interrupts(sys.unraisablehook)
        try:
            return super().__call__(*args, **kwargs)
        except KeyboardInterrupt:
            _say_interrupted("interrupted")
            _exit_interrupted()
        except SystemExit as exit_:
            if exit_.code == EXIT_INTERRUPTED:
                _say_interrupted("interrupted")
                _exit_interrupted()
            raise
        finally:
            signal.signal(signal.SIGINT, signal.SIG_IGN)


def _exit_interrupted() -> None:
    """Exit 130 now, without the interpreter's shutdown.

    CPython 3.11 marks a KeyboardInterrupt raised in code that C runs through PyRun_*
    (the import of a pybind11 module) as unhandled even when it was handled, and at exit
    then kills itself with SIGINT instead of exiting 130. The outputs are closed by now
    (atomic writes, the sweep's pool stopped); only the streams need flushing.
    """
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    os._exit(EXIT_INTERRUPTED)


app = _WbcTyper(add_completion=False, no_args_is_help=True, help=__doc__)


def _say_interrupted(message: str | None) -> None:
    """Print the interrupt message (None: it is printed already), once per process. The
    command line now ends, and ignores a further Ctrl-C: one sent again by
    `_interrupt_again` would kill it on its way out."""
    if not _state["interrupted"]:
        _state["interrupted"] = True
        if message:
            typer.echo(message, err=True)
    if _state["command_line"] and threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)


HEAVY_MODULES = ("wbc.runner.run", "wbc.distribution.qp")
"""What a command loads before its work: numba, pinocchio, MuJoCo and the QP solvers."""


def load_libraries() -> None:
    """Import `HEAVY_MODULES` with Ctrl-C held back until they are in, then raise it.

    A C extension whose initialisation a KeyboardInterrupt cuts short cannot be imported
    again: nanobind aborts the process ("type 'QPSolverOutput' was already registered",
    proxsuite's, when qpsolvers and then wbc imported it). A Ctrl-C during the start-up
    takes effect once the libraries are loaded (about a second).
    """
    import importlib

    caught: list[int] = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: caught.append(signum))
    try:
        for name in HEAVY_MODULES:
            importlib.import_module(name)
    finally:
        signal.signal(signal.SIGINT, previous)
    if caught:
        raise KeyboardInterrupt


def with_solver(config: ScenarioConfig, solver: str | None) -> ScenarioConfig:
    """The scenario with its QP solver replaced by the command line's, if given."""
    if solver is None:
        return config
    qp = config.controller.qp.model_copy(update={"solver": solver})
    controller = config.controller.model_copy(update={"qp": qp})
    return config.model_copy(update={"controller": controller})


def one_line(text: str) -> str:
    """`text` on one line (MuJoCo's and pinocchio's messages hold line breaks)."""
    return " ".join(text.split())


def fail(message: str) -> typer.Exit:
    """Print `error: <message>` on one line; the Exit to raise (status 2)."""
    typer.echo(f"error: {one_line(message)}", err=True)
    return typer.Exit(EXIT_BAD_INPUT)


def os_error_message(err: OSError) -> str:
    """'<file>: <reason>' of an I/O error."""
    reason = err.strerror or str(err)
    return f"{err.filename}: {reason}" if err.filename else reason


@contextmanager
def reported(ctx: typer.Context) -> Iterator[None]:
    """Turn what a command raises into one line and an exit status (module docstring)."""
    debug = bool(ctx.obj and ctx.obj.get("debug"))
    try:
        yield
    except typer.Exit:
        raise
    except WbcError as err:
        raise fail(str(err)) from None
    except OSError as err:
        raise fail(os_error_message(err)) from None
    except MemoryError:
        raise fail("out of memory: shorten the run or the sweep") from None
    except KeyboardInterrupt:
        _say_interrupted("interrupted")
        raise typer.Exit(EXIT_INTERRUPTED) from None
    except Exception as err:
        if caused_by_interrupt(err):  # a Ctrl-C inside a compiled call (numba's SystemError)
            _say_interrupted("interrupted")
            raise typer.Exit(EXIT_INTERRUPTED) from None
        if debug:
            raise
        first = one_line(str(err).split("\n", 1)[0])
        typer.echo(
            f"internal error: {type(err).__name__}: {first} (run `wbc --debug "
            f"{ctx.info_name} ...` to see the traceback)",
            err=True,
        )
        raise typer.Exit(EXIT_INTERNAL_ERROR) from None


def out_directory(out: Path | None, default: Path) -> Path:
    """`--out` or the default, checked to be a writable directory before any simulation."""
    path = out or default
    check_writable(path, "--out" if out is not None else "output directory")
    return path


@app.callback()
def _root(
    ctx: typer.Context,
    debug: Annotated[
        bool, typer.Option("--debug", help="Show the traceback of an internal error.")
    ] = False,
) -> None:
    """Passivity-based disturbance rejection for biped humanoids."""
    ctx.obj = {"debug": debug}
    _state["interrupted"] = False  # an invocation of its own (tests call the app in turn)


@app.command()
def run(
    ctx: typer.Context,
    scenario: Annotated[Path, typer.Argument(help="Scenario YAML file.")],
    out: Annotated[
        Path | None, typer.Option(help="Output directory (default: runs/<scenario name>).")
    ] = None,
    distribution: Annotated[
        DistributionKind | None,
        typer.Option(help="Override the scenario's contact-force distribution."),
    ] = None,
    solver: Annotated[
        str | None,
        typer.Option(help="QP solver: proxsuite, daqp_direct, or any qpsolvers solver."),
    ] = None,
    preset: Annotated[
        Preset | None,
        typer.Option(help="Run with a preset's values over the scenario's ('paper': Section III)."),
    ] = None,
    progress: Annotated[bool, typer.Option(help="Show a progress bar.")] = True,
    video: Annotated[
        bool, typer.Option(help="Also write video.mp4 and filmstrip.png (offscreen).")
    ] = False,
) -> None:
    """Simulate SCENARIO and write summary.json, log.npz, timing.npz and plot.png."""
    with reported(ctx):
        config = with_solver(load_scenario(scenario, preset), solver)
        out_dir = out_directory(out, Path("runs") / (config.name or scenario.stem))
        load_libraries()  # heavy imports after the input is checked
        from wbc.runner.run import run_scenario

        result = run_scenario(
            config, scenario.parent, out_dir, distribution, progress=progress, video=video
        )
        summary = result.summary
        keys = ("recovered", "clean", "clean_failures", "fallen", "steps", "max_com_error_m")
        keys += ("controller_tick_us_median",)
        typer.echo(json.dumps({k: summary.to_json_dict()[k] for k in keys}))
        if summary.error:
            typer.echo(f"run stopped: {summary.error} (log kept in {out_dir})", err=True)
        if summary.interrupted:
            _say_interrupted(None)  # its message is the `run stopped` line
            raise typer.Exit(EXIT_INTERRUPTED)
        if result.failure is not None:  # a bug stopped the run: its log is written
            raise result.failure
        typer.echo(f"results in {out_dir}")


@app.command()
def compare(
    ctx: typer.Context,
    scenario: Annotated[Path, typer.Argument(help="Scenario YAML file.")],
    out: Annotated[
        Path | None,
        typer.Option(help="Output directory (default: runs/<name>-compare, -vs-<preset>)."),
    ] = None,
    solver: Annotated[str | None, typer.Option(help="QP solver (see `wbc run --help`).")] = None,
    preset: Annotated[
        Preset | None,
        typer.Option(help="Compare the file as written against it under this preset instead."),
    ] = None,
) -> None:
    """Run SCENARIO with the closed form and with the QP (or as written and under
    --preset); write compare.md and compare.png."""
    with reported(ctx):
        config = with_solver(load_scenario(scenario), solver)
        # Both files are checked before anything heavy is loaded.
        under_preset = (
            None if preset is None else with_solver(load_scenario(scenario, preset), solver)
        )
        suffix = "-compare" if preset is None else f"-vs-{preset.value}"
        out_dir = out_directory(out, Path("runs") / f"{config.name or scenario.stem}{suffix}")
        load_libraries()
        from wbc.runner.compare import compare as run_compare
        from wbc.runner.compare import preset_arms

        arms = None
        if preset is not None:
            arms = preset_arms(config, under_preset, preset.value)
        result = run_compare(config, scenario.parent, out_dir, arms)
        typer.echo(result.report.read_text())
        typer.echo(f"report in {result.report}, figure in {result.figure}")


@app.command()
def sweep(
    ctx: typer.Context,
    sweep_file: Annotated[Path, typer.Argument(metavar="SWEEP", help="Sweep YAML file.")],
    out: Annotated[
        Path | None, typer.Option(help="Output directory (default: runs/sweeps/<name>).")
    ] = None,
    workers: Annotated[
        int | None, typer.Option(help="Parallel runs (default: all local cores; 1: in process).")
    ] = None,
    backend: Annotated[str, typer.Option(help="local (process pool) or ray.")] = "local",
    address: Annotated[
        str | None, typer.Option(help="Ray cluster address (with --backend ray).")
    ] = None,
    progress: Annotated[bool, typer.Option(help="Show a progress bar.")] = True,
) -> None:
    """Push-recovery envelope: bisect the largest recoverable impulse per variant and
    direction; write envelope.json, envelope.md, envelope.png (resumes from runs.jsonl)."""
    with reported(ctx):
        load_libraries()  # heavy imports after argument parsing
        from wbc.sweep.main import sweep as run_sweep

        env, result, out_dir = run_sweep(
            sweep_file, out, workers, backend, address, progress=progress
        )
        typer.echo(
            f"{env['runs']} runs ({result.runs_new} new, {result.runs_cached} cached) in "
            f"{result.wall_s:.1f} s on {result.workers} worker(s), backend {result.backend}"
        )
        if result.interrupted:
            _say_interrupted(
                f"interrupted: finished runs kept in {out_dir / 'runs.jsonl'}; rerun to resume"
            )
            raise typer.Exit(EXIT_INTERRUPTED)
        typer.echo(f"results in {out_dir}")


robot_app = typer.Typer(no_args_is_help=True, help="Check or import a robot model.")
app.add_typer(robot_app, name="robot")


@robot_app.command("check")
def robot_check(
    ctx: typer.Context,
    robot: Annotated[str, typer.Argument(help="A robot.yaml, or a built-in robot's name (cb).")],
) -> None:
    """Report ROBOT's mass, DoF and stance, and check that pinocchio and MuJoCo read its
    MJCF alike (mass matrix, gravity torques, CoM, sites and bodies at 10 configurations);
    exit 2 with one line if they do not."""
    with reported(ctx):
        from wbc.model.robot_check import check_robot, report_lines

        for line in report_lines(check_robot(robot)):
            typer.echo(line)
        typer.echo("ok: pinocchio and MuJoCo agree")


@robot_app.command("import")
def robot_import(
    ctx: typer.Context,
    urdf: Annotated[Path, typer.Argument(help="The URDF file of a biped.")],
    name: Annotated[str, typer.Option(help="The robot's name: writes OUT/NAME.xml.")],
    out: Annotated[Path, typer.Option(help="Directory for NAME.xml and robot.yaml.")],
    lock: Annotated[
        list[str] | None,
        typer.Option(help="Weld the joints this regular expression matches (repeatable)."),
    ] = None,
    hold: Annotated[
        list[str] | None,
        typer.Option(
            help="Hold the joints this regular expression matches by position servos, "
            "sensed but not driven (repeatable; never a leg joint)."
        ),
    ] = None,
    left_foot: Annotated[
        str | None, typer.Option(help="The left foot's link (default: guessed).")
    ] = None,
    right_foot: Annotated[
        str | None, typer.Option(help="The right foot's link (default: guessed).")
    ] = None,
    sole: Annotated[
        tuple[float, float] | None,
        typer.Option(
            metavar="LENGTH WIDTH",
            help="A rectangular sole [m] (default: from the foot's collision geometry).",
        ),
    ] = None,
    meshes: Annotated[
        bool,
        typer.Option(help="Keep the collision meshes as visual geoms (absolute file paths)."),
    ] = False,
    armature: Annotated[
        list[str] | None,
        typer.Option(
            metavar="REGEX=VALUE",
            help="Rotor inertia [kg m^2] of the joints the expression matches, which a URDF "
            "cannot carry (repeatable; the first match wins).",
        ),
    ] = None,
) -> None:
    """Import URDF as a torque-controlled biped: write OUT/NAME.xml (MJCF) and
    OUT/robot.yaml, then check them as `wbc robot check` does."""
    with reported(ctx):
        from wbc.urdf_import.importer import import_report_lines, import_urdf
        from wbc.urdf_import.options import parse_import_options

        options = parse_import_options(
            urdf=urdf,
            name=name,
            out=out,
            lock=tuple(lock or ()),
            hold=tuple(hold or ()),
            left_foot=left_foot,
            right_foot=right_foot,
            sole=sole,
            meshes=meshes,
            armature=tuple(armature or ()),
        )
        result = import_urdf(options)
        for line in import_report_lines(result):
            typer.echo(line)
        if result.stance_error is not None:
            raise fail(
                f"{result.robot_yaml}: written, but {result.stance_error}: edit "
                "nominal_stance or stance_seed, then `wbc robot check` it"
            )
        from wbc.model.robot_check import check_robot, report_lines

        for line in report_lines(check_robot(str(result.robot_yaml))):
            typer.echo(line)
        typer.echo(f"ok: wrote {result.model} and {result.robot_yaml}")


def main() -> None:
    app()


if __name__ == "__main__":
    main()
