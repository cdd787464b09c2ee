"""Read a YAML file strictly: bounded size, UTF-8, no duplicate keys, bounded nesting.

Every failure is a ConfigError of one line naming the file (and the line, where YAML
knows it), never an exception of the YAML library or of the operating system.
"""

from __future__ import annotations

import stat
from pathlib import Path

import yaml

from wbc.errors import ConfigError

MAX_FILE_BYTES = 1 << 20
"""Largest file read [bytes] (1 MiB; the shipped scenarios are below 2 kB)."""

MAX_DEPTH = 32
"""Deepest nesting of mappings and lists (a scenario needs 4)."""

MAX_VALUES = 100_000
"""Most values (scalars, lists, mappings) in a file, aliases counted at each use: a
billion-laughs file of nested aliases is refused, not expanded."""

_MERGE_TAG = "tag:yaml.org,2002:merge"


class _StrictLoader(yaml.SafeLoader):
    """PyYAML's safe loader, but a key given twice in one mapping is an error (PyYAML
    keeps the last silently)."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        if isinstance(node, yaml.MappingNode):
            seen: set = set()
            for key_node, _ in node.value:
                if key_node.tag == _MERGE_TAG:
                    continue  # `<<: *base` entries may be overridden by design
                key = self.construct_object(key_node, deep=True)
                try:
                    duplicate = key in seen
                except TypeError:
                    continue  # an unhashable key: the safe loader reports it below
                if duplicate:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"duplicate key {key!r}", key_node.start_mark
                    )
                seen.add(key)
        return super().construct_mapping(node, deep=deep)


def read_bytes(path: Path) -> bytes:
    """The bytes of a regular file of at most MAX_FILE_BYTES.

    Raises:
        ConfigError: missing, not a regular file, unreadable or too large.
    """
    try:
        mode = path.stat().st_mode
    except FileNotFoundError:
        raise ConfigError(f"{path}: file not found") from None
    except (OSError, ValueError) as err:
        raise ConfigError(f"{path}: cannot read it: {_reason(err)}") from None
    if stat.S_ISDIR(mode):
        raise ConfigError(f"{path}: is a directory, not a file")
    if not stat.S_ISREG(mode):
        raise ConfigError(f"{path}: not a regular file")
    try:
        with path.open("rb") as f:
            data = f.read(MAX_FILE_BYTES + 1)
    except OSError as err:
        raise ConfigError(f"{path}: cannot read it: {_reason(err)}") from None
    if len(data) > MAX_FILE_BYTES:
        raise ConfigError(f"{path}: larger than the limit of {MAX_FILE_BYTES} bytes")
    return data


def read_yaml(path: Path) -> object:
    """Parse a UTF-8 YAML file into Python data (safe types only), with the checks above.

    Raises:
        ConfigError: any failure, naming `path`.
    """
    data = read_bytes(path)
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as err:
        raise ConfigError(
            f"{path}: not UTF-8 text (byte {err.start} is {data[err.start]:#04x})"
        ) from None
    try:
        value = yaml.load(text, Loader=_StrictLoader)  # a SafeLoader: no arbitrary objects
    except yaml.YAMLError as err:
        raise ConfigError(f"{path}: not valid YAML{_where(err)}") from None
    except RecursionError:
        raise ConfigError(f"{path}: nested deeper than the limit of {MAX_DEPTH} levels") from None
    check_size(value, str(path))
    return value


def check_size(value: object, source: str) -> None:
    """ConfigError unless `value` nests at most MAX_DEPTH deep and holds at most MAX_VALUES
    values (a self-referencing alias counts without end, so it is refused too)."""
    stack: list[tuple[object, int]] = [(value, 0)]
    count = 0
    while stack:
        item, depth = stack.pop()
        count += 1
        if count > MAX_VALUES:
            raise ConfigError(
                f"{source}: more than the limit of {MAX_VALUES} values (aliases counted "
                "at each use)"
            )
        if depth > MAX_DEPTH:
            raise ConfigError(f"{source}: nested deeper than the limit of {MAX_DEPTH} levels")
        if isinstance(item, dict):
            stack.extend((v, depth + 1) for v in item.values())
            stack.extend((k, depth + 1) for k in item)
        elif isinstance(item, list | tuple | set):
            stack.extend((v, depth + 1) for v in item)


def _where(err: yaml.YAMLError) -> str:
    """' (line N: problem)' of a YAML error, as much of it as the error knows."""
    mark = getattr(err, "problem_mark", None)
    problem = getattr(err, "problem", None)
    parts = [f"line {mark.line + 1}"] if mark is not None else []
    if problem:
        parts.append(str(problem))
    return f" ({': '.join(parts)})" if parts else ""


def _reason(err: Exception) -> str:
    """The operating system's words for an OSError (or the message of a ValueError such as
    an embedded NUL)."""
    return getattr(err, "strerror", None) or str(err)
