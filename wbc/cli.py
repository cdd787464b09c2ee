"""`wbc` command line: run a scenario, compare the two distributions, sweep pushes.

Bad input ends with one line naming the field and exit status 2, never a traceback.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from wbc.config.scenario import DistributionKind, ScenarioConfig, load_scenario
from wbc.errors import WbcError

app = typer.Typer(add_completion=False, no_args_is_help=True, help=__doc__)

EXIT_BAD_INPUT = 2
"""Exit status for malformed input; a run that completes exits 0 whatever its outcome."""


def with_solver(config: ScenarioConfig, solver: str | None) -> ScenarioConfig:
    """The scenario with its QP solver replaced by the command line's, if given."""
    if solver is None:
        return config
    qp = config.controller.qp.model_copy(update={"solver": solver})
    controller = config.controller.model_copy(update={"qp": qp})
    return config.model_copy(update={"controller": controller})


def fail(message: str) -> typer.Exit:
    typer.echo(f"error: {message}", err=True)
    return typer.Exit(EXIT_BAD_INPUT)


@app.callback()
def _root() -> None:
    """Passivity-based disturbance rejection for biped humanoids."""


@app.command()
def run(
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
    progress: Annotated[bool, typer.Option(help="Show a progress bar.")] = True,
    video: Annotated[
        bool, typer.Option(help="Also write video.mp4 and filmstrip.png (offscreen).")
    ] = False,
) -> None:
    """Simulate SCENARIO and write summary.json, log.npz, timing.npz and plot.png."""
    from wbc.runner.run import run_scenario  # heavy imports after argument parsing

    try:
        config = with_solver(load_scenario(scenario), solver)
        out_dir = out or Path("runs") / (config.name or scenario.stem)
        result = run_scenario(
            config, scenario.parent, out_dir, distribution, progress=progress, video=video
        )
    except WbcError as err:
        raise fail(str(err)) from None
    summary = result.summary
    keys = ("recovered", "fallen", "steps", "max_com_error_m", "controller_tick_us_median")
    typer.echo(json.dumps({k: summary.to_json_dict()[k] for k in keys}))
    if summary.error:
        typer.echo(f"run stopped: {summary.error} (log kept in {out_dir})", err=True)
    typer.echo(f"results in {out_dir}")


@app.command()
def compare(
    scenario: Annotated[Path, typer.Argument(help="Scenario YAML file.")],
    out: Annotated[
        Path | None, typer.Option(help="Output directory (default: runs/<name>-compare).")
    ] = None,
    solver: Annotated[str | None, typer.Option(help="QP solver (see `wbc run --help`).")] = None,
) -> None:
    """Run SCENARIO with the closed form and with the QP; write compare.md and compare.png."""
    from wbc.runner.compare import compare as run_compare

    try:
        config = with_solver(load_scenario(scenario), solver)
        out_dir = out or Path("runs") / f"{config.name or scenario.stem}-compare"
        result = run_compare(config, scenario.parent, out_dir)
    except WbcError as err:
        raise fail(str(err)) from None
    typer.echo(result.report.read_text())
    typer.echo(f"report in {result.report}, figure in {result.figure}")


@app.command()
def sweep(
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
    from wbc.sweep.main import sweep as run_sweep  # heavy imports after argument parsing

    try:
        env, result, out_dir = run_sweep(
            sweep_file, out, workers, backend, address, progress=progress
        )
    except WbcError as err:
        raise fail(str(err)) from None
    typer.echo(
        f"{env['runs']} runs ({result.runs_new} new, {result.runs_cached} cached) in "
        f"{result.wall_s:.1f} s on {result.workers} worker(s), backend {result.backend}"
    )
    if result.interrupted:
        typer.echo(
            f"interrupted: finished runs kept in {out_dir / 'runs.jsonl'}; rerun to resume",
            err=True,
        )
        raise typer.Exit(130)
    typer.echo(f"results in {out_dir}")


def main() -> None:
    app()


if __name__ == "__main__":
    main()
