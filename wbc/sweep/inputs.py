"""The files a run reads besides the code, hashed for the sweep's run cache key.

A run reads its robot config (robot.yaml), the MJCF model it names, and whatever that
model pulls in: `<include file>`, and the `file` attributes of assets (meshes, height
fields, textures, skins, attached models), resolved against the compiler's `assetdir`,
`meshdir` and `texturedir` as MuJoCo does. An edit of any of them is a new key.
"""

from __future__ import annotations

import hashlib
import os
import xml.etree.ElementTree as ET
from pathlib import Path

from wbc.config.robot import load_robot, resolve_robot_path

_MESH_DIR_TAGS = frozenset({"mesh", "skin"})
"""Assets whose files MuJoCo looks up in `meshdir` (the others: `texturedir`)."""

_MAX_INCLUDES = 1000
"""Most `<include>` files followed (a cycle of includes ends there)."""


def model_files(model: Path) -> list[Path]:
    """The MJCF `model` and every file it includes or loads, each once, in reading order.

    A file that cannot be parsed is listed but not followed: the run fails on it anyway,
    and its bytes are in the key.
    """
    base = model.parent
    files: list[Path] = []
    pending = [model]
    assets: list[tuple[str, str]] = []  # (tag, file attribute)
    dirs = {"assetdir": "", "meshdir": "", "texturedir": ""}
    while pending and len(files) < _MAX_INCLUDES:
        path = pending.pop(0)
        if path in files:
            continue
        files.append(path)
        try:
            root = ET.parse(path).getroot()
        except (ET.ParseError, OSError):
            continue
        for element in root.iter():
            if element.tag == "compiler":
                dirs.update({k: v for k, v in element.attrib.items() if k in dirs})
            elif element.tag == "include" and "file" in element.attrib:
                pending.append(base / element.attrib["file"])
            else:
                assets.extend(
                    (element.tag, value)
                    for name, value in element.attrib.items()
                    if name.startswith("file")
                )
    for tag, name in assets:
        specific = dirs["meshdir"] if tag in _MESH_DIR_TAGS else dirs["texturedir"]
        directory = specific or dirs["assetdir"]
        path = base / directory / name
        if path not in files:
            files.append(path)
    return files


def robot_files(robot: str, scenario_dir: Path) -> list[Path]:
    """robot.yaml of a scenario's `robot` (built-in name or path), then its model's files."""
    config = load_robot(robot, relative_to=scenario_dir)
    return [resolve_robot_path(robot, scenario_dir), *model_files(config.model)]


def files_digest(files: list[Path]) -> str:
    """sha256 of the files' bytes and of their names relative to the first file's directory
    (a copy of the same files elsewhere has the same digest); a missing or unreadable file
    counts as such."""
    digest = hashlib.sha256()
    home = files[0].parent if files else Path()
    for path in files:
        digest.update(os.path.relpath(path, home).encode() + b"\0")
        try:
            digest.update(path.read_bytes())
        except OSError as err:
            digest.update(f"unreadable: {err.strerror}".encode())
        digest.update(b"\0")
    return digest.hexdigest()[:16]
