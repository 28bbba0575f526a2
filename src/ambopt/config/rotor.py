"""The rotor: materials, shaft sections, damping, disks and point masses."""

from __future__ import annotations

import math
from itertools import pairwise
from typing import Annotated, Literal

from pydantic import (
    Field,
    StrictBool,
    model_validator,
)

from .units import _NUMBER, FiniteFloat, Name, NonNegFloat, PositiveFloat, _Strict


class Material(_Strict):
    """Isotropic linear-elastic material.

    Give ``shear_modulus_Pa`` or ``poisson_ratio`` (or both); the missing one is
    derived from E = 2 G (1 + ν).  ν is also used by the Cowper shear coefficient.
    """

    density_kg_per_m3: NonNegFloat = Field(description="kg/m³ (0 for a massless shaft)")
    youngs_modulus_Pa: PositiveFloat
    shear_modulus_Pa: PositiveFloat | None = None
    poisson_ratio: Annotated[float, _NUMBER, Field(gt=-1.0, lt=0.5)] | None = None

    @model_validator(mode="after")
    def _elastic_pair(self) -> Material:
        if self.shear_modulus_Pa is None and self.poisson_ratio is None:
            raise ValueError("give shear_modulus_Pa (> 0) or poisson_ratio (-1 < ν < 0.5)")
        if self.shear_modulus_Pa is not None:
            nu = self.youngs_modulus_Pa / (2.0 * self.shear_modulus_Pa) - 1.0
            if not -1.0 < nu < 0.5:
                raise ValueError(
                    f"E/(2G) - 1 = {nu:.4g} is no Poisson ratio: need "
                    "shear_modulus_Pa > youngs_modulus_Pa / 3 (i.e. -1 < ν < 0.5)"
                )
            if self.poisson_ratio is not None:  # all three given: they must agree
                g = self.youngs_modulus_Pa / (2.0 * (1.0 + self.poisson_ratio))
                if abs(self.shear_modulus_Pa - g) > 0.02 * g:
                    raise ValueError(
                        f"youngs_modulus_Pa, shear_modulus_Pa and poisson_ratio disagree: "
                        f"E/(2(1 + ν)) = {g:.4g} Pa against shear_modulus_Pa = "
                        f"{self.shear_modulus_Pa:.4g} Pa (within 2 % needed; or give two)"
                    )
        return self

    @property
    def G(self) -> float:
        """Shear modulus, Pa."""
        if self.shear_modulus_Pa is not None:
            return self.shear_modulus_Pa
        assert self.poisson_ratio is not None
        return self.youngs_modulus_Pa / (2.0 * (1.0 + self.poisson_ratio))

    @property
    def nu(self) -> float:
        """Poisson ratio (given, or derived from E and G)."""
        if self.poisson_ratio is not None:
            return self.poisson_ratio
        return self.youngs_modulus_Pa / (2.0 * self.G) - 1.0


#: the shortest element, as a share of its outer diameter: a Timoshenko element whose
#: length is far below its diameter is shear-dominated and ill-conditioned (a 1e-9 m
#: section had ARPACK fail to converge after 90 s); a thin collar is a few per cent
MIN_ELEMENT_ASPECT = 1e-3


class ShaftSection(_Strict):
    """A cylindrical (optionally hollow) length of shaft of one material.

    ``mass_outer_diameter_m`` lets a section carry non-structural material
    (lamination stacks, sleeves, magnets): it adds mass and inertia of the same
    density out to that diameter without adding stiffness.
    """

    name: Name = ""
    length_m: PositiveFloat
    outer_diameter_m: PositiveFloat
    inner_diameter_m: NonNegFloat = 0.0
    material: str
    n_elements: Annotated[int, _NUMBER, Field(ge=1, le=2000)] | None = None
    mass_outer_diameter_m: PositiveFloat | None = None

    @model_validator(mode="after")
    def _diameters(self) -> ShaftSection:
        if self.inner_diameter_m >= self.outer_diameter_m:
            raise ValueError(
                f"inner_diameter_m ({self.inner_diameter_m}) must be < outer_diameter_m "
                f"({self.outer_diameter_m})"
            )
        if self.mass_outer_diameter_m is not None and (
            self.mass_outer_diameter_m < self.outer_diameter_m
        ):  # it adds material outside the shaft; below it the rotor lost mass silently
            raise ValueError(
                f"mass_outer_diameter_m ({self.mass_outer_diameter_m}) must be at least "
                f"outer_diameter_m ({self.outer_diameter_m}): it adds non-structural "
                "material outside the shaft"
            )
        n = self.n_elements or 1
        if self.length_m / n < MIN_ELEMENT_ASPECT * self.outer_diameter_m:
            raise ValueError(
                f"elements of length_m / n_elements = {self.length_m / n:.3g} m on an "
                f"outer_diameter_m of {self.outer_diameter_m} m are degenerate: an element "
                f"must be at least {MIN_ELEMENT_ASPECT:g} of its diameter long"
            )
        return self


class DampingConfig(_Strict):
    """Structural damping of the shaft.

    ``rayleigh``: C = α M + β K_shaft from two (ζ, ω) pairs (reference § 4.4).
    ``modal``: ratios applied to the elastic modes of the free-free, non-spinning
    shaft (degenerate pairs share one ratio; the last ratio is repeated).
    """

    model: Literal["none", "rayleigh", "modal"] = "none"
    pairs: list[tuple[Annotated[float, _NUMBER, Field(ge=0, lt=1)], PositiveFloat]] = Field(
        default_factory=list,
        description="rayleigh: [[zeta, omega_rad_per_s], [zeta, omega_rad_per_s]]",
    )
    ratios: list[Annotated[float, _NUMBER, Field(ge=0, lt=1)]] = Field(default_factory=list)

    @model_validator(mode="after")
    def _consistent(self) -> DampingConfig:
        if self.model == "rayleigh":
            if len(self.pairs) != 2:
                raise ValueError("rayleigh damping needs exactly two pairs [zeta, omega_rad_per_s]")
            if math.isclose(self.pairs[0][1], self.pairs[1][1], rel_tol=1e-9):
                raise ValueError("rayleigh damping needs two different frequencies")
        elif self.pairs:
            raise ValueError("pairs is only used with model = 'rayleigh'")
        if self.model == "modal" and not self.ratios:
            raise ValueError("modal damping needs ratios = [zeta_1, zeta_2, ...]")
        if self.model != "modal" and self.ratios:
            raise ValueError("ratios is only used with model = 'modal'")
        return self


class RotorConfig(_Strict):
    """The shaft: sections and mesh, element options, structural damping."""

    sections: list[ShaftSection] = Field(min_length=1)
    node_positions_m: list[FiniteFloat] | None = Field(
        default=None,
        description="explicit mesh: increasing positions from 0 to the total length that "
        "include every section boundary (then sections give no n_elements)",
    )
    mass_matrix: Literal["consistent", "lumped"] = "consistent"
    shear_coefficient: Literal["cowper"] | PositiveFloat = "cowper"
    shear_deformation: StrictBool = True
    rotary_inertia: StrictBool = True
    gyroscopic: StrictBool = True
    damping: DampingConfig = DampingConfig()

    @property
    def length_m(self) -> float:
        """Total shaft length, m."""
        return float(sum(s.length_m for s in self.sections))

    @model_validator(mode="after")
    def _mesh(self) -> RotorConfig:
        if self.node_positions_m is None:
            return self
        given = [i for i, s in enumerate(self.sections) if s.n_elements is not None]
        if given:
            raise ValueError(
                f"sections {given} give n_elements although node_positions_m is set; use one"
            )
        nodes = self.node_positions_m
        if len(nodes) < 2:
            raise ValueError("node_positions_m needs at least 2 positions")
        if any(b <= a for a, b in pairwise(nodes)):
            raise ValueError("node_positions_m must increase strictly")
        d_min = min(s.outer_diameter_m for s in self.sections)
        short = min(b - a for a, b in pairwise(nodes))
        if short < MIN_ELEMENT_ASPECT * d_min:
            raise ValueError(
                f"node_positions_m: an element of {short:.3g} m is degenerate (at least "
                f"{MIN_ELEMENT_ASPECT:g} of the smallest outer_diameter_m, {d_min} m)"
            )
        total = self.length_m
        tol = 1e-9 * max(total, 1.0)
        if abs(nodes[0]) > tol or abs(nodes[-1] - total) > tol:
            raise ValueError(
                f"node_positions_m must run from 0 to the total section length {total:.9g} m"
            )
        x = 0.0
        for i, s in enumerate(self.sections[:-1]):
            x += s.length_m
            if min(abs(n - x) for n in nodes) > tol:
                raise ValueError(f"node_positions_m lacks the end of section {i} at {x:.9g} m")
        return self

    def mesh_nodes(self) -> list[float]:
        """Node positions along the axis, m (from the sections or the explicit list)."""
        if self.node_positions_m is not None:
            return list(self.node_positions_m)
        nodes = [0.0]
        x = 0.0
        for s in self.sections:
            n = s.n_elements or 1
            for k in range(1, n + 1):
                nodes.append(x + s.length_m * k / n)
            x += s.length_m
        return nodes


class Disk(_Strict):
    """A rigid disk at a node, by its inertias or by its geometry.

    By inertias: ``mass_kg``, ``polar_inertia_kg_m2``, ``transverse_inertia_kg_m2``
    (about its own centre).  By geometry: ``outer_diameter_m``, ``inner_diameter_m``,
    ``width_m`` and ``material`` (a name from ``materials``).
    """

    name: Name = ""
    node: Annotated[int, _NUMBER, Field(ge=1)]
    mass_kg: NonNegFloat | None = None
    polar_inertia_kg_m2: NonNegFloat | None = None
    transverse_inertia_kg_m2: NonNegFloat | None = None
    outer_diameter_m: PositiveFloat | None = None
    inner_diameter_m: NonNegFloat | None = None
    width_m: PositiveFloat | None = None
    material: str | None = None

    @model_validator(mode="after")
    def _one_way(self) -> Disk:
        inert = (self.mass_kg, self.polar_inertia_kg_m2, self.transverse_inertia_kg_m2)
        geom = (self.outer_diameter_m, self.width_m, self.material)
        by_inertia = any(v is not None for v in inert)
        by_geometry = any(v is not None for v in geom) or self.inner_diameter_m is not None
        if by_inertia and by_geometry:
            raise ValueError("give a disk either by inertias or by geometry, not both")
        if by_inertia and any(v is None for v in inert):
            raise ValueError(
                "a disk by inertias needs mass_kg, polar_inertia_kg_m2 and transverse_inertia_kg_m2"
            )
        if not by_inertia:
            if any(v is None for v in geom):
                raise ValueError(
                    "a disk by geometry needs outer_diameter_m, width_m and material "
                    "(inner_diameter_m defaults to 0)"
                )
            assert self.outer_diameter_m is not None
            if (self.inner_diameter_m or 0.0) >= self.outer_diameter_m:
                raise ValueError("inner_diameter_m must be < outer_diameter_m")
        return self


class PointMass(_Strict):
    """A concentrated mass without rotary inertia at a node."""

    name: Name = ""
    node: Annotated[int, _NUMBER, Field(ge=1)]
    mass_kg: NonNegFloat
