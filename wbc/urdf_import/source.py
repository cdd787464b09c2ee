"""Read a URDF with MuJoCo's own URDF compiler, its mesh files found on disk."""

from __future__ import annotations

from pathlib import Path

import mujoco

from wbc.errors import ConfigError


def read_urdf(path: Path) -> mujoco.MjSpec:
    """The URDF at `path` as MuJoCo reads it (`MjSpec.from_file`), every mesh file an
    absolute path.

    MuJoCo's URDF reader keeps the collision geometry only (`discardvisual`), turns
    continuous joints into unlimited hinges and each joint's `<limit effort>` into its
    actuator force range.

    Raises:
        ConfigError: the file is missing, MuJoCo cannot read it, or a mesh it names is not
            on disk.
    """
    if not _is_file(path):
        raise ConfigError(f"{path}: file not found")
    try:
        spec = mujoco.MjSpec.from_file(str(path))
    except Exception as err:  # MuJoCo raises ValueError, pybind11 may raise others
        raise ConfigError(f"{path}: MuJoCo cannot read it: {err}") from None
    if spec.worldbody.first_body() is None:
        raise ConfigError(f"{path}: no link: nothing to import")
    home = path.resolve().parent
    for mesh in spec.meshes:
        mesh.file = str(find_mesh(mesh.file, home, path))
    spec.strippath = False  # the files are absolute now; MuJoCo would keep the name only
    # The visual elements are gone already; the geoms made visual later must stay.
    spec.compiler.discardvisual = False
    return spec


def find_mesh(name: str, home: Path, urdf: Path) -> Path:
    """The file a URDF's mesh `name` refers to: an absolute path, a path relative to the
    URDF's directory `home`, or `package://<package>/<rest>`: `<rest>` in the nearest
    directory at or above `home` that is named `<package>` or holds one of that name.

    Raises:
        ConfigError: no such file.
    """
    if name.startswith("package:/"):  # MuJoCo's reader may fold the URI's double slash
        package, _, rest = name.split(":/", 1)[1].lstrip("/").partition("/")
        for directory in (home, *home.parents):
            root = directory if directory.name == package else directory / package
            if _is_file(root / rest):
                return root / rest
        raise ConfigError(
            f"{urdf}: mesh {name}: no directory above {home} is or holds the package "
            f"{package!r} with {rest}"
        )
    candidate = Path(name) if Path(name).is_absolute() else home / name
    if not _is_file(candidate):
        raise ConfigError(f"{urdf}: mesh file not found: {candidate}")
    return candidate


def _is_file(path: Path) -> bool:
    """Whether `path` is an existing file; False for a name the system refuses."""
    try:
        return path.is_file()
    except (OSError, ValueError):
        return False
