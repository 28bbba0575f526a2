"""Load and validate configs; turn every problem into a message that names its field.

This is the only place that reads config files.  It raises :class:`ConfigError`,
which the CLI reports with exit code 2 and no traceback.
"""

from __future__ import annotations

import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from .schema import SystemConfig

__all__ = ["ConfigError", "apply_overrides", "load_config", "parse_config"]


class ConfigError(ValueError):
    """Invalid input; ``problems`` holds one line per problem (field path: message)."""

    def __init__(self, source: str, problems: list[str]) -> None:
        self.source = source
        self.problems = problems
        super().__init__(f"{source}: " + "; ".join(problems))

    def report(self) -> str:
        """Multi-line human-readable report."""
        lines = [f"{self.source}: {len(self.problems)} problem(s)"]
        lines += [f"  - {p}" for p in self.problems]
        return "\n".join(lines)


_UNION_TAGS = {"lead_lag", "notch", "low_pass", "rational"}  # the filters' tags
_CONTROL_TAGS = {"loop", "ideal_pd"}


def _format_validation_error(err: ValidationError) -> list[str]:
    out = []
    for e in err.errors(include_url=False):
        parts = [str(p) for p in e["loc"]]
        # tagged unions put the tag into the path ("filters.0.notch.gain",
        # "bearings.0.control.loop.proportional"): drop it, so the path is the file's
        parts = [
            p
            for i, p in enumerate(parts)
            if not (
                (p in _UNION_TAGS and i > 0 and parts[i - 1].isdigit())
                or (p in _CONTROL_TAGS and i > 0 and parts[i - 1] in ("control", "control_z"))
            )
        ]
        loc = ".".join(parts)
        msg = e["msg"]
        if msg.startswith("Value error, "):
            msg = msg[len("Value error, ") :]
        if e["type"] == "extra_forbidden":
            msg = "unknown key (not part of the schema; check its spelling)"
        elif (
            "input" in e
            and e["type"] not in ("missing",)
            and not isinstance(e["input"], (dict, list))
        ):
            msg = f"{msg} (got {e['input']!r})"
        out.append(f"{loc}: {msg}" if loc else msg)
    return out


def parse_config(data: Mapping[str, Any], source: str = "<config>") -> SystemConfig:
    """Validate a config given as a mapping (already parsed TOML).

    Parameters
    ----------
    data : Mapping
        The config data, as ``tomllib`` returns it (tables as dicts).
    source : str, default "<config>"
        Name of where the data came from (a file path); it prefixes the messages of a
        ``ConfigError``.

    Returns
    -------
    SystemConfig
        The validated config.

    Raises
    ------
    ConfigError
        With one line per problem, each naming the field path and the allowed range.
    """
    try:
        return SystemConfig.model_validate(dict(data))
    except ValidationError as err:
        raise ConfigError(source, _format_validation_error(err)) from None


def load_config(path: str | Path, overrides: Mapping[str, Any] | None = None) -> SystemConfig:
    """Read a TOML config file, apply optional dotted-path overrides and validate it.

    Parameters
    ----------
    path : str or pathlib.Path
        TOML file, read as UTF-8.
    overrides : Mapping, optional
        ``{"operating.speed_rpm": 3600, "bearings.0.kyy_N_per_m": 1e6}``: values set
        before validation (list items by index), in the units the field names state.

    Returns
    -------
    SystemConfig
        The validated config.

    Raises
    ------
    ConfigError
        If the file is missing, unreadable or malformed TOML, an override path does not
        exist, or validation fails.
    """
    p = Path(path)
    src = str(p)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(src, ["file not found"]) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(src, [f"cannot read file: {exc}"]) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(src, [f"malformed TOML: {exc}"]) from None
    if overrides:
        data = _set_paths(data, overrides, src)
    return parse_config(data, src)


def apply_overrides(config: SystemConfig, overrides: Mapping[str, Any]) -> SystemConfig:
    """Return a new validated config with dotted-path values replaced.

    Parameters
    ----------
    config : SystemConfig
        The config to start from; it is not modified.
    overrides : Mapping
        Dotted path to new value, as for ``load_config``, e.g.
        ``{"operating.speed_rpm": 3600}`` (list items by index).

    Returns
    -------
    SystemConfig
        A new, validated config; error messages name their source
        ``"<name> (overridden)"``.

    Raises
    ------
    ConfigError
        If a path names no place in the config, or the new values fail validation.
    """
    data = config.model_dump(mode="python", exclude_unset=False)
    return parse_config(_set_paths(data, overrides, "<overrides>"), f"{config.name} (overridden)")


def _set_paths(data: dict[str, Any], overrides: Mapping[str, Any], src: str) -> dict[str, Any]:
    """``data`` with the dotted paths set: a new tree that copies the dicts and lists along
    the paths and shares every other branch with ``data``, which is left as it is (a
    deep copy of a whole system config cost an optimization half a millisecond a
    design)."""
    out = dict(data)
    fresh = {id(out)}  # containers of the new tree (each copied once)

    def child(node: Any, k: str) -> Any:
        if isinstance(node, list):
            key: Any = int(k)
            nxt = node[key]
        elif isinstance(node, dict):
            key = k
            if k not in node:  # a table the data does not have yet
                nxt = node[k] = {}
                fresh.add(id(nxt))
                return nxt
            nxt = node[k]
            if not isinstance(nxt, dict | list):  # a value (or None): no place below it
                raise TypeError(k)
        else:
            raise TypeError(k)
        if isinstance(nxt, dict | list) and id(nxt) not in fresh:
            nxt = dict(nxt) if isinstance(nxt, dict) else list(nxt)
            fresh.add(id(nxt))
            node[key] = nxt
        return nxt

    problems = []
    for path, value in overrides.items():
        keys = path.split(".")
        node: Any = out
        try:
            for k in keys[:-1]:
                node = child(node, k)
            last = keys[-1]
            if isinstance(node, list):
                node[int(last)] = value
            else:
                node[last] = value
        except (IndexError, ValueError, TypeError, AttributeError):
            problems.append(f"{path}: no such place in the config")
    if problems:
        raise ConfigError(src, problems)
    return out
