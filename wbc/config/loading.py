"""Read a YAML file into a pydantic model, turning every failure into one ConfigError line."""

from __future__ import annotations

from pathlib import Path
from typing import TypeVar

import yaml
from pydantic import BaseModel, ValidationError

from wbc.errors import ConfigError

M = TypeVar("M", bound=BaseModel)


def format_validation_error(err: ValidationError, source: str) -> str:
    """One line naming the first offending field, as `source: field.path: message`."""
    first = err.errors()[0]
    location = ".".join(str(part) for part in first["loc"]) or "<top level>"
    message = first["msg"]
    if first["type"] == "extra_forbidden":
        message = "unknown key"
    extra = f" (and {err.error_count() - 1} more)" if err.error_count() > 1 else ""
    return f"{source}: {location}: {message}{extra}"


def read_yaml_mapping(path: Path) -> dict:
    """Parse a YAML file whose top level must be a mapping."""
    if not path.is_file():
        raise ConfigError(f"{path}: file not found")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" (line {mark.line + 1})" if mark is not None else ""
        raise ConfigError(f"{path}: not valid YAML{where}") from None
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
