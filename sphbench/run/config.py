"""A run described in a TOML file (``sphbench run --config FILE.toml``)::

    case = "dambreak"
    scheme = "delta+visc"            # optional: a sweep's scheme variant (sphbench.core.scheme)
    probes = ["gauge:x=2.5", "pressure:x=4,y=0.2,size=0.05"]   # optional: sphbench.run.user_probes
    out = "results/long_tank.h5"     # optional: the result file

    [references]                     # optional: measured series of probes (sphbench.evaluation.user_reference)
    H1 = "h1_measured.csv"
    P2 = { file = "p2_measured.csv", shift = 0.02, rms_bar = 500.0 }

    [parameters]                     # any of the case's parameters (sphbench describe CASE)
    dx = 0.03
    tank_length = 4.0

Parameters given on the command line (``--set``, ``--dx``, ...) override the file's. Every problem (a file
that is not TOML, an unknown key, a value of the wrong type) is one line naming the file and the key.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from sphbench.run.schema import read_utf8

KEYS = ("case", "scheme", "probes", "out", "parameters", "references")


class ConfigError(ValueError):
    """A run configuration that cannot be used; the message names the file."""


@dataclass
class RunConfig:
    case: str
    parameters: dict = field(default_factory=dict)
    probes: list = field(default_factory=list)
    out: str | None = None
    references: list = field(default_factory=list)


def parameter_table(data: dict, where: str, error=ConfigError) -> dict:
    """A TOML document's ``[parameters]`` table, checked to hold plain values (numbers, bools, strings) for
    ``Case.resolve``; ``error`` (a ValueError type) names ``where`` (run configurations, external manifests)."""
    params = data.get("parameters", {})
    if not isinstance(params, dict):
        raise error(f"{where}: 'parameters' must be a table ([parameters])")
    for key, value in params.items():
        if not isinstance(value, (int, float, bool, str)):
            raise error(f"{where}: parameter {key!r} must be a number, a bool or a string, got "
                        f"{type(value).__name__}")
    return dict(params)


def load_run_config(path) -> RunConfig:
    path = Path(path)
    try:
        data = tomllib.loads(read_utf8(path, ConfigError, f"--config {path}"))
    except tomllib.TOMLDecodeError as err:
        raise ConfigError(f"--config {path}: not valid TOML: {err}") from None
    unknown = sorted(set(data) - set(KEYS))
    if unknown:
        raise ConfigError(f"--config {path}: unknown key {unknown[0]!r}; allowed: {', '.join(KEYS)}")
    if not isinstance(data.get("case"), str):
        raise ConfigError(f"--config {path}: 'case' must be given as a string (sphbench list names them)")
    params = parameter_table(data, f"--config {path}", ConfigError)
    if "scheme" in data:
        if not isinstance(data["scheme"], str):
            raise ConfigError(f"--config {path}: 'scheme' must be a string such as \"delta+visc\"")
        from sphbench.core.scheme import Scheme
        params = {**Scheme.variant_overrides(data["scheme"]), **params}
    probes = data.get("probes", [])
    if not isinstance(probes, list) or not all(isinstance(p, str) for p in probes):
        raise ConfigError(f"--config {path}: 'probes' must be a list of strings such as [\"gauge:x=2.5\"]")
    out = data.get("out")
    if out is not None and not isinstance(out, str):
        raise ConfigError(f"--config {path}: 'out' must be a path string")
    if out is not None and not Path(out).is_absolute():
        out = str(path.parent / out)   # relative to the file, as a user reading it expects
    references = []
    if "references" in data:   # file paths relative to the configuration, as ``out``
        from sphbench.evaluation.user_reference import UserReferenceError, from_table
        try:
            references = from_table(data["references"], f"--config {path}", path.parent)
        except UserReferenceError as err:
            raise ConfigError(str(err)) from None
    return RunConfig(data["case"], params, list(probes), out, references)
