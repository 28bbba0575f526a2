"""ambopt: flexible rotors on active magnetic bearings: model, simulate, optimize."""

from .api import analyze
from .analysis import CampbellResult, ModalResult, campbell, modal_analysis
from .config import ConfigError, example_names, example_path, SystemConfig, apply_overrides, load_config, parse_config
from .system import System, build_system

__version__ = "0.1.0"

__all__ = [
    "CampbellResult",
    "ConfigError",
    "ModalResult",
    "System",
    "SystemConfig",
    "apply_overrides",
    "analyze",
    "build_system",
    "example_names",
    "example_path",
    "campbell",
    "load_config",
    "modal_analysis",
    "parse_config",
]
