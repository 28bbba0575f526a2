"""ambopt: flexible rotors on active magnetic bearings: model, simulate, optimize."""

from .analysis import CampbellResult, ModalResult, campbell, modal_analysis
from .api import analyze
from .config import (
    ConfigError,
    SystemConfig,
    apply_overrides,
    example_names,
    example_path,
    load_config,
    parse_config,
)
from .system import System, build_system

__version__ = "0.1.0"

__all__ = [
    "CampbellResult",
    "ConfigError",
    "ModalResult",
    "System",
    "SystemConfig",
    "analyze",
    "apply_overrides",
    "build_system",
    "campbell",
    "example_names",
    "example_path",
    "load_config",
    "modal_analysis",
    "parse_config",
]
