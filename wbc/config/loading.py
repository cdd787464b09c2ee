"""Read a YAML file into a pydantic model, turning every failure into one ConfigError line."""

from __future__ import annotations

from pathlib import Path
from typing import TypeVar

from pydantic import BaseModel, ValidationError

from wbc.config.strict_yaml import read_yaml
from wbc.errors import ConfigError

M = TypeVar("M", bound=BaseModel)

_VALUE_ERROR = "Value error, "


def format_validation_error(err: ValidationError, source: str) -> str:
    """One line naming the first offending field, as `source: field.path: message`.

    A check of the whole file (a model validator) names its fields in its own message:
    it is given without a location of its own. A field that may be one of several types
    (`directions`: a count or a list) fails once per type: the failure that reached
    deepest into the value is reported, without pydantic's names of the types.
    """
    errors = err.errors()
    first = errors[0]
    alternatives = [
        e for e in errors if e["loc"][:1] == first["loc"][:1] and any(map(_is_tag, e["loc"]))
    ]
    if alternatives:
        first = max(alternatives, key=lambda e: len(e["loc"]))
    location = ".".join(str(part) for part in first["loc"] if not _is_tag(part))
    message = first["msg"]
    if first["type"] == "extra_forbidden":
        message = "unknown key"
    if not location and message.startswith(_VALUE_ERROR):
        prefix = ""
        message = message.removeprefix(_VALUE_ERROR)
    else:
        prefix = f"{location or '<top level>'}: "
    more = err.error_count() - max(1, len(alternatives))
    extra = f" (and {more} more)" if more > 0 else ""
    return f"{source}: {prefix}{message}{extra}"


def _is_tag(part: str | int) -> bool:
    """Whether a location part is pydantic's name of a union member ('constrained-int',
    'tuple[constrained-float, ...]'), not a key or an index."""
    return isinstance(part, str) and not part.isidentifier()


def deep_merge(base: dict, update: dict) -> dict:
    """`base` with `update` merged in, mappings recursively (a scenario's data under a
    preset's or a sweep variant's overrides). Neither argument changes."""
    out = dict(base)
    for key, value in update.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = value
    return out


def read_yaml_mapping(path: Path) -> dict:
    """Parse a YAML file whose top level must be a mapping (wbc.config.strict_yaml)."""
    data = read_yaml(path)
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: the top level must be a mapping of keys to values")
    return data


def load_yaml_model(path: Path, model: type[M], context: dict | None = None) -> M:
    """Parse `path` into `model`, raising ConfigError that names the bad field."""
    data = read_yaml_mapping(path)
    try:
        return model.model_validate(data, context=context)
    except ValidationError as err:
        raise ConfigError(format_validation_error(err, str(path))) from None
