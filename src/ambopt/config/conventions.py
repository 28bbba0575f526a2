"""Config model of the reference's conventions (see :mod:`ambopt.conventions`).

In a config or a problem file::

    conventions = "reference"            # every reading of the reference at once

    [conventions]                        # or a preset with single settings changed
    preset = "corrected"
    amplification_factor = "all_eigenvalues"
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from ..conventions import PRESETS, Conventions

__all__ = ["ConventionsConfig"]


class ConventionsConfig(BaseModel):
    """A preset (``"corrected"`` default, or ``"reference"``) and single overrides."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    preset: Literal["corrected", "reference"] = "corrected"
    heteropolar_loop_mmf: Literal["two_coils", "one_coil"] | None = None
    coil_area: Literal["copper_over_packing", "copper_times_packing"] | None = None
    back_iron: Literal["full_ring", "as_printed"] | None = None
    pole_area: Literal["exact", "segments"] | None = None
    homopolar_stator_planes: Literal[1, 2] | None = None
    flux_derate: Annotated[float, Field(gt=0, le=1)] | None = None
    coil_inductance: Literal["circuit", "eq40"] | None = None
    max_flux_density: Literal["trajectory", "max_current_instant"] | None = None
    amplification_factor: Literal["lateral_modes", "all_eigenvalues"] | None = None
    heteropolar_bh: Literal["material", "eq29"] | None = None
    homopolar_ohmic: Literal["coil_groups", "eq135"] | None = None
    windage_air: Literal["config", "table6"] | None = None

    @model_validator(mode="before")
    @classmethod
    def _preset_name(cls, data: Any) -> Any:
        return {"preset": data} if isinstance(data, str) else data

    def resolve(self) -> Conventions:
        """The settings in force: the preset with the given overrides."""
        changes = self.model_dump(exclude={"preset"})
        return PRESETS[self.preset].with_overrides(**changes)
