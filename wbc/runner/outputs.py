"""Output sets written so that an interruption never leaves a corrupt or mixed set.

A set is a directory of named files, one of them the marker (a run's summary.json, a
sweep's envelope.json, a comparison's compare.md) that says the set is complete. Writing
a set:

1. `begin_set` removes the old marker and the old optional files first: from then on the
   directory holds no marker, so what is left of an older set cannot pass for the new one;
2. every file goes to a temporary name beside its final one and is renamed over it
   (`write_atomic`; a rename within a directory is atomic), so no file is ever partly
   written under its own name;
3. the marker is written last.

An interrupt (SIGINT, SIGKILL) at any instant leaves either the previous complete set or a
directory without a marker, never new files beside an old marker.
"""

from __future__ import annotations

import contextlib
import json
import os
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import TYPE_CHECKING

from wbc.errors import OutputError

if TYPE_CHECKING:
    from wbc.runner.log import RunLog
    from wbc.runner.summary import RunSummary
    from wbc.runner.survival import Motion

TEMPORARY_PREFIX = ".wbc-partial-"
"""Name prefix of a file being written: `.wbc-partial-<pid>-<final name>`."""


def temporary_name(path: Path) -> Path:
    """Where `path` is written before its rename; it keeps the suffix, from which
    matplotlib and imageio take the format."""
    return path.with_name(f"{TEMPORARY_PREFIX}{os.getpid()}-{path.name}")


def write_atomic(path: Path, write: Callable[[Path], None]) -> None:
    """`write(temporary)`, its bytes flushed to the disk, then the temporary file renamed
    to `path` and the rename flushed too (`_sync`): after a crash of the machine, `path`
    holds the old file or the whole new one, never a renamed empty one. On any failure or
    interrupt the temporary file is removed and `path` is left as it was."""
    temporary = temporary_name(path)
    try:
        write(temporary)
        _sync(temporary)
        os.replace(temporary, path)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise
    _sync(path.parent)


def _sync(path: Path) -> None:
    """fsync a file or a directory (a rename lives in its directory); where the system
    cannot fsync a directory (Windows), nothing."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def write_text_atomic(path: Path, text: str) -> None:
    """`path` holds `text` (UTF-8), written by `write_atomic`."""
    write_atomic(path, lambda temporary: temporary.write_text(text, encoding="utf-8"))


def begin_set(out_dir: Path, marker: str, optional: Iterable[str] = ()) -> None:
    """Make `out_dir` and mark it incomplete: remove the old `marker`, the `optional` files
    (those a new set may not rewrite) and temporary files left by killed writers."""
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / marker).unlink(missing_ok=True)
    for name in optional:
        (out_dir / name).unlink(missing_ok=True)
    for leftover in out_dir.glob(f"{TEMPORARY_PREFIX}*"):
        if not _writer_alive(leftover.name):
            leftover.unlink(missing_ok=True)


def check_writable(path: Path, label: str) -> None:
    """OutputError unless `path` is a directory, or can be made one, in which files can be
    created; the check creates and removes a probe file and leaves nothing behind.

    Args:
        path: the output directory.
        label: how the message names it (`--out`, `output directory`).
    """
    created: list[Path] = []
    try:
        existing = path
        missing = []
        while not existing.exists() and not existing.is_symlink():
            missing.append(existing)
            existing = existing.parent
        if not existing.is_dir():
            where = "is" if existing == path else f"lies under {existing}, which is"
            raise OutputError(f"{label} {path}: {where} not a directory")
        for directory in reversed(missing):
            directory.mkdir()
            created.append(directory)
        probe = temporary_name(path / "probe")
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as err:
        reason = err.strerror or str(err)
        raise OutputError(f"{label} {path}: cannot write there: {reason}") from None
    finally:
        for directory in reversed(created):
            with contextlib.suppress(OSError):
                directory.rmdir()


def _writer_alive(name: str) -> bool:
    """Whether the process that is writing temporary file `name` still runs (this one
    included)."""
    pid_text = name.removeprefix(TEMPORARY_PREFIX).partition("-")[0]
    if not pid_text.isdigit():
        return False
    pid = int(pid_text)
    if pid == os.getpid():
        return False  # a leftover of this process: nothing of it is being written now
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


RUN_MARKER = "summary.json"
"""The file that marks a run's directory complete, written last."""

VIDEO_FILES = ("video.mp4", "filmstrip.png")
"""A run's optional files (`--video`): removed when a set begins, rewritten only if asked."""


def write_run_set(
    out_dir: Path,
    summary: RunSummary,
    log: RunLog,
    render: Callable[[Path], None] | None = None,
    motion: Motion | None = None,
) -> None:
    """A run's outputs as one set: log.npz, timing.npz, plot.png, what `render(out_dir)`
    writes (video.mp4, filmstrip.png), and summary.json last.

    Args:
        out_dir: the run's directory (created if missing).
        summary: the run's summary, written as summary.json (strict JSON).
        log: the run's log, written as log.npz and timing.npz.
        render: writes the video files into the directory given, atomically; None: none.
        motion: the run's motion as the hardware saw it, for the plot's margins panel.
    """
    from wbc.runner.log import write_npz
    from wbc.runner.plot import plot_run  # matplotlib only when writing

    begin_set(out_dir, RUN_MARKER, optional=VIDEO_FILES)
    for name, arrays in log.files().items():
        write_atomic(out_dir / name, lambda temporary, a=arrays: write_npz(temporary, a))
    write_atomic(out_dir / "plot.png", lambda temporary: plot_run(log, summary, temporary, motion))
    if render is not None:
        render(out_dir)
    text = json.dumps(summary.to_json_dict(), indent=2, allow_nan=False) + "\n"
    write_text_atomic(out_dir / RUN_MARKER, text)
