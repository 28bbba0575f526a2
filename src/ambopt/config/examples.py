"""Registry of the shipped examples (TOML files inside the ``ambopt.examples`` package)."""

from __future__ import annotations

from importlib import resources

__all__ = ["example_names", "example_path", "example_text"]


def _files() -> dict[str, str]:
    root = resources.files("ambopt.examples")
    return {
        entry.name.removesuffix(".toml"): entry.name
        for entry in root.iterdir()
        if entry.name.endswith(".toml")
    }


def example_names() -> list[str]:
    """Names of the shipped examples, sorted."""
    return sorted(_files())


def example_text(name: str) -> str:
    """The TOML text of a shipped example.

    Raises
    ------
    KeyError
        If ``name`` is no shipped example.
    """
    files = _files()
    key = name.removesuffix(".toml")
    if key not in files:
        raise KeyError(f"unknown example {name!r}; available: {', '.join(sorted(files))}")
    return resources.files("ambopt.examples").joinpath(files[key]).read_text(encoding="utf-8")


def example_path(name: str) -> str:
    """Filesystem path of a shipped example (for `load_config`)."""
    files = _files()
    key = name.removesuffix(".toml")
    if key not in files:
        raise KeyError(f"unknown example {name!r}; available: {', '.join(sorted(files))}")
    return str(resources.files("ambopt.examples").joinpath(files[key]))
