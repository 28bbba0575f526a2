"""Assemble the free–free rotor: shaft elements, disks and point masses.

Global DOF of node ``n`` (0-based) and local DOF ``k`` is ``6 n + k`` with
``k`` in ``[x, y, z, θx, θy, θz]``.  Matrices are ``scipy.sparse`` CSR.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from ..config.schema import Disk, RotorConfig, SystemConfig
from . import elements as el
from .damping import damping_matrix

__all__ = [
    "DOF",
    "DiskProps",
    "RotorModel",
    "assemble",
    "build_rotor",
    "csr_entries",
    "disk_props",
    "lateral_dofs",
    "submatrix",
]

DOF = {"x": 0, "y": 1, "z": 2, "tx": 3, "ty": 4, "tz": 5}


def lateral_dofs(n_dof: int) -> NDArray:
    """The lateral DOFs (y, z, θ_y, θ_z of every node), ascending.

    Parameters
    ----------
    n_dof : int
        DOFs of the model (6 per node).

    Returns
    -------
    ndarray of int
        Their 0-based indices.
    """
    ks = (DOF["y"], DOF["z"], DOF["ty"], DOF["tz"])
    return np.sort(np.concatenate([np.arange(k, n_dof, 6) for k in ks]))


def csr_entries(X: Any) -> tuple[sp.csr_matrix, NDArray]:
    """X as a canonical CSR (each row's columns sorted, no repeats) and the row of each of
    its stored entries (its ``indices`` and ``data`` give the columns and values).

    Parameters
    ----------
    X : scipy.sparse matrix
        Any sparse format.

    Returns
    -------
    C : scipy.sparse.csr_matrix
        X itself when it is a canonical CSR, else a canonical copy (a caller's matrix is
        never changed in place).
    rows : ndarray of int
        The row of each stored entry, in storage order.
    """
    C = sp.csr_matrix(X)
    if not C.has_canonical_format:  # on a copy: sp.csr_matrix shares a CSR's arrays
        C = C.copy()
        C.sum_duplicates()
    return C, np.repeat(np.arange(C.shape[0]), np.diff(C.indptr))


def submatrix(X: Any, idx: NDArray, dense: bool = False) -> Any:
    """X[idx][:, idx] for sorted ``idx``, as a dense array or CSR, in one pass over the
    entries of a CSR X (a third of the time of scipy's two fancy-indexing steps).  The
    CSR keeps X's entries in their order (explicit zeros included), so products with
    it equal those with scipy's indexed copy.

    Parameters
    ----------
    X : scipy.sparse matrix or ndarray
        Square matrix (n × n).
    idx : ndarray of int
        Sorted, distinct 0-based rows and columns to keep.
    dense : bool, default False
        Return a dense array instead of a CSR matrix.

    Returns
    -------
    ndarray or scipy.sparse.csr_matrix
        The (m × m) submatrix, m = ``idx.size``.
    """
    if not sp.issparse(X):
        return np.asarray(X)[np.ix_(idx, idx)]
    X, rows = csr_entries(X)
    n, m = X.shape[0], idx.size
    pos = np.full(n, -1)
    pos[idx] = np.arange(m)
    r = pos[rows]
    k = pos[X.indices]
    keep = (r >= 0) & (k >= 0)
    if dense:
        out = np.zeros((m, m))
        out[r[keep], k[keep]] = X.data[keep]
        return out
    indptr = np.concatenate([[0], np.cumsum(np.bincount(r[keep], minlength=m))])
    return sp.csr_matrix((X.data[keep], k[keep], indptr), shape=(m, m))


@dataclass(frozen=True)
class DiskProps:
    """Rigid disk (or point mass) at a 0-based node: mass kg, inertias kg·m²."""

    node: int
    mass: float
    polar: float
    transverse: float
    name: str = ""
    outer_diameter: float | None = None  # m, for drawing only
    width: float | None = None  # m, for drawing only


@dataclass(frozen=True)
class RotorModel:
    """Free–free rotor matrices and the geometry behind them (SI units).

    ``M``, ``K``, ``C`` are symmetric; ``G`` is skew and multiplies the spin speed
    Ω (rad/s): M q̈ + (C + Ω G) q̇ + K q = f.
    """

    nodes: NDArray  # node positions, m
    props: el.SectionProps
    outer_diameter: NDArray  # per element, m (structural)
    inner_diameter: NDArray  # per element, m
    mass_outer_diameter: NDArray  # per element, m
    disks: tuple[DiskProps, ...]
    M: sp.csr_matrix
    K: sp.csr_matrix
    G: sp.csr_matrix
    C: sp.csr_matrix
    section_of_element: NDArray = field(repr=False)

    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return int(self.nodes.size)

    @property
    def n_dof(self) -> int:
        """Number of DOFs, 6 per node."""
        return 6 * self.n_nodes

    @property
    def length(self) -> float:
        """Shaft length, m."""
        return float(self.nodes[-1] - self.nodes[0])

    def dof(self, node: int, name: str) -> int:
        """Global index of a DOF ('x', 'y', 'z', 'tx', 'ty', 'tz') at a 0-based node."""
        return 6 * node + DOF[name]

    def rigid_body_vectors(self, about: float | None = None) -> dict[str, NDArray]:
        """Rigid-body displacement fields: unit translations and small rotations.

        Rotations are about axes through x = ``about`` (default: the centre of mass).
        """
        x0 = self.centre_of_mass() if about is None else about
        n = self.n_dof
        out = {}
        for k, name in enumerate(("x", "y", "z", "tx")):
            v = np.zeros(n)
            v[k::6] = 1.0
            out[name] = v
        ry = np.zeros(n)  # rotation about y: z = −(x − x0) θ, θy = θ
        ry[2::6] = -(self.nodes - x0)
        ry[4::6] = 1.0
        rz = np.zeros(n)  # rotation about z: y = (x − x0) θ, θz = θ
        rz[1::6] = self.nodes - x0
        rz[5::6] = 1.0
        out["ty"], out["tz"] = ry, rz
        return out

    @property
    def mass(self) -> float:
        """Total mass, kg (from the assembled mass matrix)."""
        v = np.zeros(self.n_dof)
        v[1::6] = 1.0
        return float(v @ (self.M @ v))

    def centre_of_mass(self) -> float:
        """Axial position of the centre of mass, m."""
        v = np.zeros(self.n_dof)
        v[1::6] = 1.0
        w = np.zeros(self.n_dof)
        w[1::6] = self.nodes
        return float(v @ (self.M @ w)) / self.mass

    def inertias(self) -> tuple[float, float]:
        """(polar, transverse about the centre of mass), kg·m², from M."""
        r = self.rigid_body_vectors()
        return float(r["tx"] @ (self.M @ r["tx"])), float(r["tz"] @ (self.M @ r["tz"]))


def disk_props(disk: Disk, node0: int, config: SystemConfig) -> DiskProps:
    """Mass and inertias of a configured disk (geometry → solid annulus).

    A disk given by geometry is a uniform annulus of outer and inner diameters d_o, d_i
    and width w: m = ρ π (d_o² − d_i²) w / 4, I_p = m (d_o² + d_i²) / 8 and
    I_t = I_p / 2 + m w² / 12 (about a diameter through its centre).

    Parameters
    ----------
    disk : Disk
        The configured disk: by ``mass_kg`` and its inertias (kg·m²), or by
        ``outer_diameter_m``, ``inner_diameter_m``, ``width_m`` (m) and ``material``.
    node0 : int
        0-based node the disk sits at (the config's 1-based ``disk.node`` minus 1).
    config : SystemConfig
        The config whose ``materials`` give the density (kg/m³) of a disk by geometry.

    Returns
    -------
    DiskProps
        Node, mass (kg), polar and transverse inertias (kg·m²) and name; a disk by
        geometry also carries its outer diameter and width (m) for drawing.
    """
    if disk.mass_kg is not None:
        assert disk.polar_inertia_kg_m2 is not None and disk.transverse_inertia_kg_m2 is not None
        return DiskProps(
            node0, disk.mass_kg, disk.polar_inertia_kg_m2, disk.transverse_inertia_kg_m2, disk.name
        )
    assert disk.outer_diameter_m is not None and disk.width_m is not None and disk.material
    rho = config.materials[disk.material].density_kg_per_m3
    do, di, w = disk.outer_diameter_m, disk.inner_diameter_m or 0.0, disk.width_m
    m = rho * np.pi / 4.0 * (do**2 - di**2) * w
    ip = m * (do**2 + di**2) / 8.0
    it = 0.5 * ip + m * w**2 / 12.0
    return DiskProps(node0, float(m), float(ip), float(it), disk.name, do, w)


def _section_props(rotor: RotorConfig, config: SystemConfig) -> tuple:
    nodes = np.asarray(rotor.mesh_nodes(), dtype=float)
    mid = 0.5 * (nodes[:-1] + nodes[1:])
    bounds = np.cumsum([0.0] + [s.length_m for s in rotor.sections])
    sec = np.clip(np.searchsorted(bounds, mid) - 1, 0, len(rotor.sections) - 1)
    S = [rotor.sections[i] for i in sec]
    mats = [config.materials[s.material] for s in S]
    do = np.array([s.outer_diameter_m for s in S])
    di = np.array([s.inner_diameter_m for s in S])
    dm = np.array([s.mass_outer_diameter_m or s.outer_diameter_m for s in S])
    E = np.array([m.youngs_modulus_Pa for m in mats])
    G = np.array([m.G for m in mats])
    nu = np.array([m.nu for m in mats])
    rho = np.array([m.density_kg_per_m3 for m in mats])
    A = np.pi / 4 * (do**2 - di**2)
    I = np.pi / 64 * (do**4 - di**4)
    Am = np.pi / 4 * (dm**2 - di**2)
    Im = np.pi / 64 * (dm**4 - di**4)
    if not rotor.shear_deformation:
        kappa = np.full(do.size, np.inf)
    elif rotor.shear_coefficient == "cowper":
        kappa = el.cowper_shear_coefficient(do, di, nu)
    else:
        kappa = np.full(do.size, float(rotor.shear_coefficient))
    props = el.SectionProps(
        length=np.diff(nodes),
        E=E,
        G=G,
        area=A,
        inertia=I,
        polar=2 * I,
        kappa=kappa,
        rho_area=rho * Am,
        rho_inertia=rho * Im,
        rho_polar=2 * rho * Im,
    )
    return nodes, props, do, di, dm, sec


def assemble(blocks: NDArray, n_nodes: int) -> sp.csr_matrix:
    """Sum 12×12 element blocks (n_el, 12, 12) into a sparse global matrix.

    Element ``e`` joins nodes ``e`` and ``e + 1``, so its block goes to the global DOFs
    ``6 e … 6 e + 11``; overlapping entries of neighbouring elements are added.

    Parameters
    ----------
    blocks : numpy.ndarray
        Element matrices, shape ``(n_el, 12, 12)``, in any unit (as ``stiffness``,
        ``consistent_mass``, ``lumped_mass`` or ``gyroscopic`` return them).
    n_nodes : int
        Number of nodes of the mesh (``n_el + 1`` for a single shaft).

    Returns
    -------
    scipy.sparse.csr_matrix
        Global matrix, shape ``(6 n_nodes, 6 n_nodes)``, in the unit of the blocks.
    """
    n_el = blocks.shape[0]
    idx = (6 * np.arange(n_el))[:, None] + np.arange(12)[None, :]
    rows = np.repeat(idx[:, :, None], 12, axis=2)
    cols = np.repeat(idx[:, None, :], 12, axis=1)
    n = 6 * n_nodes
    return sp.csr_matrix((blocks.ravel(), (rows.ravel(), cols.ravel())), shape=(n, n))


_CACHE: dict[str, RotorModel] = {}
_CACHE_SIZE = 8


def _rotor_key(config: SystemConfig) -> str:
    """Everything the rotor model depends on: sections, disks, point masses, materials."""
    parts = [config.rotor.model_dump_json()]
    parts += [d.model_dump_json() for d in config.disks]
    parts += [p.model_dump_json() for p in config.point_masses]
    parts += [f"{k}={m.model_dump_json()}" for k, m in sorted(config.materials.items())]
    return "\n".join(parts)


def build_rotor(config: SystemConfig) -> RotorModel:
    """The free–free rotor model of a config (shaft, disks, point masses, damping).

    Memoized on the rotor's own inputs: an optimization that varies only bearings and
    controllers builds its rotor once (the modal damping's eigen-solve alone took 30 % of a
    feasible ch. 8 evaluation).  The model is frozen; callers copy its matrices before
    adding to them.

    Parameters
    ----------
    config : SystemConfig
        Validated config; its ``rotor``, ``disks``, ``point_masses`` and ``materials``
        define the model (bearings and controllers do not enter).

    Returns
    -------
    RotorModel
        The free–free rotor: node positions (m), section properties and the global
        sparse matrices, shape ``(6 n_nodes, 6 n_nodes)``: M (kg to kg·m²), K (N/m to
        N·m/rad), G per unit spin speed in rad/s (kg to kg·m²) and C (N·s/m to
        N·m·s/rad).  The object may be shared with other callers through the cache.
    """
    key = _rotor_key(config)
    hit = _CACHE.get(key)
    if hit is not None:
        return hit
    model = _build_rotor(config)
    if len(_CACHE) >= _CACHE_SIZE:
        _CACHE.pop(next(iter(_CACHE)))
    _CACHE[key] = model
    return model


def _build_rotor(config: SystemConfig) -> RotorModel:
    rotor = config.rotor
    nodes, props, do, di, dm, sec = _section_props(rotor, config)
    n_nodes = nodes.size
    if rotor.mass_matrix == "consistent":
        Me = el.consistent_mass(props, rotor.rotary_inertia)
    else:
        Me = el.lumped_mass(props, rotor.rotary_inertia)
    Ke = el.stiffness(props)
    K = assemble(Ke, n_nodes)
    M = assemble(Me, n_nodes).tolil()
    G = assemble(el.gyroscopic(props), n_nodes) if rotor.gyroscopic else sp.csr_matrix(K.shape)
    G = G.tolil()
    disks = [disk_props(d, d.node - 1, config) for d in config.disks]
    disks += [DiskProps(p.node - 1, p.mass_kg, 0.0, 0.0, p.name) for p in config.point_masses]
    for d in disks:
        b = 6 * d.node
        for k in range(3):
            M[b + k, b + k] += d.mass
        M[b + 3, b + 3] += d.polar
        M[b + 4, b + 4] += d.transverse
        M[b + 5, b + 5] += d.transverse
        if rotor.gyroscopic:
            G[b + 4, b + 5] += d.polar
            G[b + 5, b + 4] -= d.polar
    M = M.tocsr()
    G = G.tocsr()
    C = damping_matrix(rotor.damping, M, K)
    return RotorModel(
        nodes=nodes,
        props=props,
        outer_diameter=do,
        inner_diameter=di,
        mass_outer_diameter=dm,
        disks=tuple(disks),
        M=M,
        K=K,
        G=G,
        C=C,
        section_of_element=sec,
    )
