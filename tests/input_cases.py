"""Generated inputs for the bad-input suites: every bounded number of the schemas, with
values inside and outside its range, and the other classes of malformed input.

Deterministic: a fixed seed, no wall clock. Each case is a scenario (as a mapping, or as
the bytes of a file) and what it must give: a ConfigError naming `field`, or a run.
"""

from __future__ import annotations

import copy
import json
import math
import random
import types
import typing
from dataclasses import dataclass

import annotated_types
import yaml
from pydantic import BaseModel

from wbc.config.scenario import ScenarioConfig

SEED = 18
"""The seed of every generator here (issue 18)."""

MAX_TICKS = 120_000
MAX_PHYSICS_STEPS = 1_200_000
MIN_PHYSICS_TIMESTEP_S = 1e-5
MAX_DURATION_S = 120.0
MAX_PUSH_FORCE_N = 1e5
"""The run-size and push limits docs/scenarios.md states ("Limits"; wbc.config.limits)."""


def tick_count(duration: float, control_period: float) -> int:
    """Control ticks of a run, as docs/scenarios.md defines them."""
    return math.ceil(round(duration / control_period, 9))


BASE = {
    "name": "generated",
    "duration": 0.3,
    "pushes": [
        {
            "body": "torso",
            "point": [0.0, 0.0, 0.1],
            "force": [60.0, -20.0, 0.0],
            "start": 0.1,
            "duration": 0.1,
        }
    ],
    "stance": {"left_foot": [0.0, 0.09, 0.0], "right_foot": [0.0, -0.09, 0.0], "com_height": 0.85},
    "controller": {
        "balance": {"kp_per_mass": [100.0, 100.0, 50.0], "kd_per_mass": [50.0, 50.0, 5.0]}
    },
    "expect": {"recovered": True, "steps": {"at_least": 0, "at_most": 2}},
}
"""A valid, short scenario with a push (CB's nominal stance written out): every case
changes one thing of it."""


@dataclass(frozen=True)
class NumberField:
    """A bounded number of the scenario schema.

    Attributes:
        path: keys and indices from the top of a scenario mapping.
        integer: an int field (else float).
        low, high: the bounds; `low_open`/`high_open`: whether the bound itself is refused.
    """

    path: tuple[str | int, ...]
    integer: bool
    low: float
    high: float
    low_open: bool
    high_open: bool

    @property
    def dotted(self) -> str:
        """The path as the loader's messages name it (pushes.0.force.1)."""
        return ".".join(str(part) for part in self.path)


def _bounds(metadata: list) -> tuple[float, float, bool, bool]:
    low, high, low_open, high_open = -math.inf, math.inf, False, False
    for item in metadata:
        if isinstance(item, annotated_types.Gt):
            low, low_open = float(item.gt), True
        elif isinstance(item, annotated_types.Ge):
            low = float(item.ge)
        elif isinstance(item, annotated_types.Lt):
            high, high_open = float(item.lt), True
        elif isinstance(item, annotated_types.Le):
            high = float(item.le)
    return low, high, low_open, high_open


def _fields_of(annotation: object, metadata: list, path: tuple, sample: dict) -> list:
    """The NumberFields under one annotation (sample: example keys of dicts)."""
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        inner, *extra = typing.get_args(annotation)
        more = [m for e in extra for m in getattr(e, "metadata", [e])]
        return _fields_of(inner, [*metadata, *more], path, sample)
    if origin in (typing.Union, types.UnionType):
        found = []
        for option in typing.get_args(annotation):
            if option is not type(None):
                found += _fields_of(option, metadata, path, sample)
        return found
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return number_fields(annotation, path, sample)
    if origin is tuple:
        args = typing.get_args(annotation)
        if len(args) == 2 and args[1] is Ellipsis:
            return _fields_of(args[0], [], (*path, 0), sample)
        return [f for i, a in enumerate(args) for f in _fields_of(a, [], (*path, i), sample)]
    if origin is dict:
        key = sample.get(path[-1])
        if key is None:
            return []
        return _fields_of(typing.get_args(annotation)[1], [], (*path, key), sample)
    if annotation in (int, float):
        low, high, low_open, high_open = _bounds(metadata)
        return [NumberField(path, annotation is int, low, high, low_open, high_open)]
    return []


def number_fields(
    model: type[BaseModel] = ScenarioConfig, path: tuple = (), sample: dict | None = None
) -> list[NumberField]:
    """Every int and float field of `model`, nested models, tuples and dicts included
    (a dict field is entered with the key `sample` gives for its name)."""
    sample = {"damping": "legs"} if sample is None else sample
    found = []
    for name, info in model.model_fields.items():
        found += _fields_of(info.annotation, list(info.metadata), (*path, name), sample)
    return found


def set_at(data: dict, path: tuple, value: object) -> dict:
    """A deep copy of `data` with `value` at `path`; missing mappings on the way are
    created (lists must exist in `data`)."""
    out = copy.deepcopy(data)
    node = out
    for part in path[:-1]:
        node = node.setdefault(part, {}) if isinstance(node, dict) else node[part]
    node[path[-1]] = value
    return out


def outside_values(field: NumberField, rng: random.Random) -> list[object]:
    """Values `field` must refuse: non-finite, absurd, just beyond each bound."""
    values: list[object] = [math.nan, math.inf, -math.inf, 1e308, -1e308, "nan", ".inf"]
    for bound, sign, is_open in ((field.low, -1, field.low_open), (field.high, 1, field.high_open)):
        if math.isfinite(bound):
            step = 1 if field.integer else max(abs(bound), 1.0) * 10 ** -rng.randint(1, 6)
            beyond = bound + sign * step
            values.append(int(beyond) if field.integer else beyond)
            if is_open:
                values.append(int(bound) if field.integer else bound)
    if field.integer:
        values += [10**400, 2.5]
    return values


def inside_values(field: NumberField, rng: random.Random) -> list[float]:
    """Values `field` accepts: its closed bounds, just inside open ones, a random one."""
    low = field.low if not field.low_open else field.low + max(abs(field.low), 1e-3) * 1e-3
    high = field.high if not field.high_open else field.high - max(abs(field.high), 1e-3) * 1e-3
    values = [low, high, rng.uniform(low, high)]
    return [round(v) if field.integer else v for v in values]


@dataclass(frozen=True)
class Case:
    """One generated input file and what it must give.

    Attributes:
        kind: its class (issue 18's list: number, encoding, structure, push, name,
            run_size, sweep).
        name: unique, for the test ids.
        content: the file's bytes.
        expect: a text the one-line error must hold; None: the input is valid.
        command: `run` (a scenario) or `sweep` (a sweep file).
        filename: the file's name (its stem is the default run name).
    """

    kind: str
    name: str
    content: bytes
    expect: str | None
    command: str = "run"
    filename: str = "case.yaml"


def as_yaml(data: object) -> bytes:
    """YAML of `data` (NaN and infinities as .nan and .inf)."""
    return yaml.safe_dump(data, sort_keys=False).encode()


def number_cases(rng: random.Random) -> list[Case]:
    """Every bounded number set to each value it must refuse (non-finite, absurd, beyond
    a bound): the error names the field."""
    cases = []
    for field in number_fields():
        for k, value in enumerate(outside_values(field, rng)):
            content = as_yaml(set_at(BASE, field.path, value))
            cases.append(Case("number", f"{field.dotted}-{k}", content, f"{field.dotted}:"))
    return cases


def encoding_cases(rng: random.Random) -> list[Case]:
    """Bytes that are not UTF-8 YAML: random binary, Latin-1, UTF-16 and UTF-32, NUL,
    truncated or overlong sequences; and a valid file with a UTF-8 byte-order mark."""
    text = as_yaml(BASE).decode()
    cases = [
        Case("encoding", f"random-{k}", rng.randbytes(rng.randint(1, 4096)), "case.yaml")
        for k in range(24)
    ]
    described = text + "description: caf\u00e9 na\u00efve\n"
    for codec in ("latin-1", "cp1252", "utf-16", "utf-16-be", "utf-32"):
        cases.append(Case("encoding", codec, described.encode(codec), "not UTF-8 text"))
    for k, bad in enumerate((b"\xc0\xaf", b"\xed\xa0\x80", b"\xe2\x82", b"\xff\xfe\xfd")):
        cases.append(Case("encoding", f"invalid-utf8-{k}", text.encode() + bad, "not UTF-8"))
    cases.append(Case("encoding", "nul", text.encode() + b"description: a\x00b\n", "YAML"))
    cases.append(Case("encoding", "bom", b"\xef\xbb\xbf" + text.encode(), None))
    return cases


def _json_pairs(pairs: object) -> str:
    """JSON (hence YAML) text of nested (key, value) pair lists, repeats kept."""
    if isinstance(pairs, list) and pairs and all(isinstance(p, tuple) for p in pairs):
        return "{" + ", ".join(f"{json.dumps(k)}: {_json_pairs(v)}" for k, v in pairs) + "}"
    return json.dumps(pairs)


def _pairs(data: object) -> object:
    if isinstance(data, dict):
        return [(k, _pairs(v)) for k, v in data.items()]
    return data


def structure_cases(rng: random.Random) -> list[Case]:
    """Deep nesting, alias bombs, self-references, duplicate keys at every level, a top
    level that is not a mapping, unhashable keys, unsafe tags, an oversized file."""
    text = as_yaml(BASE).decode()
    cases = []
    for depth in (33, 60, 400, 5000, 60000):
        for style, (opening, closing) in {"list": ("[", "]"), "map": ("{a: ", "}")}.items():
            nested = opening * depth + "1" + closing * depth
            content = (text + f"description: {nested}\n").encode()
            cases.append(Case("structure", f"deep-{style}-{depth}", content, "nested deeper"))
    block = "".join("  " * level + "a:\n" for level in range(40)) + "  " * 40 + "a: 1\n"
    cases.append(Case("structure", "deep-block", (text + "extra:\n" + block).encode(), "nested"))
    for levels, width in ((6, 10), (9, 9), (20, 2)):
        lines = ["l0: &l0 [1, 1]"]
        for level in range(1, levels):
            lines.append(f"l{level}: &l{level} [" + ", ".join([f"*l{level - 1}"] * width) + "]")
        content = (text + "description:\n" + "".join(f"  {x}\n" for x in lines)).encode()
        cases.append(Case("structure", f"alias-bomb-{levels}x{width}", content, "limit of"))
    selfref = (text + "description: &a [1, *a]\n").encode()
    cases.append(Case("structure", "self-reference", selfref, "limit of"))
    # Duplicate keys, at every mapping of BASE, with the second value random.
    pairs = _pairs(BASE)
    mappings: list[tuple] = []

    def collect(node: object, path: tuple) -> None:
        if isinstance(node, list) and node and all(isinstance(p, tuple) for p in node):
            mappings.append(path)
            for i, (_, v) in enumerate(node):
                collect(v, (*path, i))
        elif isinstance(node, list):
            for i, v in enumerate(node):
                collect(v, (*path, ("item", i)))

    collect(pairs, ())
    for m, path in enumerate(mappings):
        duplicated = copy.deepcopy(pairs)
        node = duplicated
        for step in path:
            node = node[step[1]] if isinstance(step, tuple) else node[step][1]
        key, value = node[rng.randrange(len(node))]
        node.append((key, value if rng.random() < 0.5 else rng.uniform(0.0, 1.0)))
        content = _json_pairs(duplicated).encode()
        cases.append(Case("structure", f"duplicate-{m}-{key}", content, f"duplicate key {key!r}"))
    for k, top in enumerate(("- 1\n- 2\n", "3\n", "null\n", "", "just text\n", "[duration]\n")):
        cases.append(Case("structure", f"top-{k}", top.encode(), "top level must be a mapping"))
    cases.append(Case("structure", "unhashable", (text + "? [a, b]\n: 1\n").encode(), "YAML"))
    unsafe = (text + "description: !!python/object/apply:os.system ['true']\n").encode()
    cases.append(Case("structure", "unsafe-tag", unsafe, "not valid YAML"))
    huge = (text + "description: " + "x" * (1 << 20) + "\n").encode()
    cases.append(Case("structure", "oversized", huge, "larger than the limit"))
    return cases


def push_cases(rng: random.Random) -> list[Case]:
    """Pushes that do not act on a robot body, or not within the run, or on no tick."""
    cases = []
    for body in ("world", "", "nose", "floor", rng.choice(["Torso", "torso ", "pelvis2"])):
        data = set_at(BASE, ("pushes", 0, "body"), body)
        cases.append(Case("push", f"body-{body!r}", as_yaml(data), "pushes[0].body:"))
    for k in range(6):
        start = rng.uniform(0.3, 120.0) if k % 2 else rng.uniform(0.21, 0.299)
        data = set_at(BASE, ("pushes", 0, "start"), start)
        cases.append(Case("push", f"late-{k}", as_yaml(data), "pushes.0: ends at"))
    for k in range(4):
        data = set_at(BASE, ("pushes", 0, "duration"), rng.uniform(1e-9, 0.00099))
        cases.append(Case("push", f"short-{k}", as_yaml(data), "shorter than control_period"))
    second = copy.deepcopy(BASE)
    second["pushes"].append({**BASE["pushes"][0], "start": 0.25})
    cases.append(Case("push", "second-late", as_yaml(second), "pushes.1: ends at"))
    return cases


def name_cases(rng: random.Random) -> list[Case]:
    """Run names that would leave the output root or name no directory of their own."""
    names = ["..", ".", "../x", "../../x", "/tmp/x", "a/b", "a\\b", "x\0y", "x\ny", ""]
    names += ["n" * 101, "runs/../../etc"]
    names += ["".join(rng.choice("ab./") for _ in range(rng.randint(2, 12))) + "/" for _ in "abc"]
    cases = [
        Case("name", f"name-{k}", as_yaml({**BASE, "name": name}), "name:")
        for k, name in enumerate(names)
    ]
    stemless = {k: v for k, v in BASE.items() if k != "name"}
    for k, filename in enumerate(("...yaml", "..yaml")):
        cases.append(Case("name", f"stem-{k}", as_yaml(stemless), "name:", filename=filename))
    return cases


def run_size_cases(rng: random.Random) -> list[Case]:
    """Durations, periods and substeps each within range whose product is beyond the
    run-size limits (ticks, physics steps, physics step length)."""
    cases = []
    for k in range(12):
        period = 10 ** rng.uniform(-4, -3)
        ticks = rng.uniform(1.05, 3.0) * MAX_TICKS
        duration = min(ticks * period, MAX_DURATION_S)
        if tick_count(duration, period) <= MAX_TICKS:
            continue
        data = {**BASE, "duration": duration, "control_period": period}
        cases.append(Case("run_size", f"ticks-{k}", as_yaml(data), "duration:"))
    for k in range(6):
        period = rng.uniform(1e-4, 1e-3)
        substeps = rng.randint(int(period / MIN_PHYSICS_TIMESTEP_S) + 1, 100)
        data = {**BASE, "control_period": period, "physics_substeps": substeps}
        cases.append(Case("run_size", f"timestep-{k}", as_yaml(data), "physics_substeps:"))
    for k in range(6):
        substeps = rng.randint(11, 100)
        duration = rng.uniform(1.05, 1.5) * MAX_PHYSICS_STEPS / substeps * 1e-3
        data = {**BASE, "duration": duration, "physics_substeps": substeps}
        cases.append(Case("run_size", f"steps-{k}", as_yaml(data), "physics_substeps:"))
    return cases


SWEEP_BASE = {
    "duration": 0.3,
    "directions": [0.0, 90.0],
    "push": {"body": "pelvis", "point": [0.0, 0.0, 0.0], "start": 0.1, "duration": 0.1},
    "impulse": {"upper": 40.0, "resolution": 20.0},
    "variants": [{"name": "a", "stepping": False, "distribution": "closed-form"}],
}
"""A valid sweep (tiny.yaml's, shorter); `base` is added with the base scenario's path."""


def sweep_cases(rng: random.Random, base: str) -> list[Case]:
    """Sweep files with non-finite or absurd numbers, a resolution below the rounding of
    the probes, a force beyond the limit, a push on the world, a name leaving the root."""
    sweep = {"base": base, **SWEEP_BASE}
    paths = [
        ("directions", 0),
        ("directions", 1),
        ("push", "point", 0),
        ("push", "start"),
        ("push", "duration"),
        ("impulse", "upper"),
        ("impulse", "lower"),
        ("impulse", "resolution"),
        ("duration",),
    ]
    cases = []
    for path in paths:
        dotted = ".".join(str(p) for p in path)
        for k, value in enumerate((math.nan, math.inf, -math.inf, 1e308, -1e308, "nan")):
            data = set_at(sweep, path, value)
            cases.append(Case("sweep", f"{dotted}-{k}", as_yaml(data), dotted, "sweep"))
    for k in range(6):
        resolution = 10 ** rng.uniform(-15, -8.01)
        data = set_at(sweep, ("impulse", "resolution"), resolution)
        cases.append(Case("sweep", f"resolution-{k}", as_yaml(data), "impulse.resolution", "sweep"))
    for k in range(4):
        upper = rng.uniform(1.01, 50.0) * MAX_PUSH_FORCE_N * 0.1
        data = set_at(sweep, ("impulse", "upper"), min(upper, 1e5))
        cases.append(Case("sweep", f"force-{k}", as_yaml(data), "impulse.upper", "sweep"))
    for k, (count, expect) in enumerate(((0, "directions"), (361, "directions"))):
        cases.append(
            Case("sweep", f"count-{k}", as_yaml({**sweep, "directions": count}), expect, "sweep")
        )
    world = set_at(sweep, ("push", "body"), "world")
    cases.append(Case("sweep", "world", as_yaml(world), "push.body: 'world'", "sweep"))
    for k, name in enumerate(("../x", "/abs", "..")):
        cases.append(Case("sweep", f"name-{k}", as_yaml({**sweep, "name": name}), "name:", "sweep"))
    late = set_at(sweep, ("push", "start"), 0.25)
    cases.append(Case("sweep", "late", as_yaml(late), "push: ends at", "sweep"))
    by_duration = {**sweep, "push": {**sweep["push"], "vary": "duration", "force": 5e4}}
    cases.append(Case("sweep", "short-probe", as_yaml(by_duration), "push.force", "sweep"))
    cases.append(Case("sweep", "valid", as_yaml(sweep), None, "sweep"))
    return cases


def all_cases(base_scenario: str) -> list[Case]:
    """Every generated case, in a fixed order (SEED)."""
    rng = random.Random(SEED)
    return [
        *number_cases(rng),
        *encoding_cases(rng),
        *structure_cases(rng),
        *push_cases(rng),
        *name_cases(rng),
        *run_size_cases(rng),
        *sweep_cases(rng, base_scenario),
    ]
