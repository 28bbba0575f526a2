"""Gyroscopic whirl split: a closed-form Jeffcott–Stodola rotor and a published
multi-disk example at rest and at speed; Campbell tracking and whirl labels."""

from __future__ import annotations

import numpy as np
import pytest

import ambopt

E = 2.1e11
D, L = 0.03, 1.0
EI = E * np.pi * D**4 / 64
MASS, IT, IP = 10.0, 4.0, 8.0
K_T = 48 * EI / L**3  # mid-span lateral stiffness of a pinned-pinned shaft
K_R = 12 * EI / L  # mid-span tilt stiffness


def _jeffcott(**extra):
    """Massless Euler–Bernoulli shaft, pinned by very stiff springs, disk at mid-span."""
    return ambopt.parse_config(
        {
            "name": "jeffcott",
            "materials": {
                "m": {"density_kg_per_m3": 0.0, "youngs_modulus_Pa": E, "poisson_ratio": 0.3}
            },
            "rotor": {
                "sections": [
                    {"length_m": L, "outer_diameter_m": D, "material": "m", "n_elements": 4}
                ],
                "shear_deformation": False,
                "rotary_inertia": False,
            },
            "disks": [
                {
                    "node": 3,
                    "mass_kg": MASS,
                    "polar_inertia_kg_m2": IP,
                    "transverse_inertia_kg_m2": IT,
                }
            ],
            "bearings": [
                {"name": n, "node": k, "kyy_N_per_m": 1e14, "kzz_N_per_m": 1e14}
                for n, k in (("a", 1), ("b", 5))
            ],
            **extra,
        }
    )


def _closed_form(omega):
    """Translation, backward tilt, forward tilt natural frequencies (rad/s)."""
    wt = np.sqrt(K_T / MASS)
    s = np.sqrt((IP * omega) ** 2 + 4 * IT * K_R)
    return wt, (-IP * omega + s) / (2 * IT), (IP * omega + s) / (2 * IT)


@pytest.mark.parametrize("rpm", [0.0, 150.0, 600.0, 2000.0])
def test_jeffcott_whirl_split(rpm):
    sys_ = ambopt.build_system(_jeffcott())
    m = ambopt.modal_analysis(sys_, rpm, n_modes=6)
    w = m.damped_natural_frequencies_hz * 2 * np.pi
    lat = np.array([k == "lateral" for k in m.kinds])
    wt, wb, wf = _closed_form(rpm * np.pi / 30)
    got = np.sort(w[lat])[:4]
    want = np.sort([wt, wt, wb, wf])
    # stiff end springs (1e14 N/m vs 4e5 N/m) shift frequencies by ~1e-9
    np.testing.assert_allclose(got, want, rtol=1e-7)
    if rpm > 0:
        i_f = int(np.argmin(np.abs(w - wf)))
        i_b = int(np.argmin(np.abs(w - wb)))
        assert m.whirl[i_f] == "forward" and m.whirl[i_b] == "backward"
        assert m.whirl_ratio[i_f] == pytest.approx(1.0, abs=1e-6)  # circular orbits
    assert m.stability == "marginal"  # undamped


def test_campbell_tracks_crossing_modes():
    """The forward tilt branch crosses the translation branch near 37.5 rad/s; tracking by
    MAC keeps each branch on its closed-form curve through the crossing."""
    speeds = np.linspace(0.0, 250.0, 51) * 30 / np.pi
    c = ambopt.campbell(ambopt.build_system(_jeffcott()), speeds, n_modes=4)
    wt, wb, wf = _closed_form(speeds * np.pi / 30)
    curves = {"t": np.full_like(speeds, wt), "b": wb, "f": wf}
    matched = []
    for j in range(c.n_branches):
        w = c.frequencies_hz[:, j] * 2 * np.pi
        errs = {k: np.max(np.abs(w / v - 1)) for k, v in curves.items()}
        best = min(errs, key=errs.get)
        assert errs[best] < 1e-6, (j, errs)
        matched.append(best)
    assert sorted(matched) == ["b", "f", "t", "t"]
    assert c.branch_whirl()[matched.index("f")] == "forward"
    assert c.branch_whirl()[matched.index("b")] == "backward"
    crossings = ambopt.analysis.synchronous_crossings(c)
    fw = [x for x in crossings if x["branch"] == matched.index("f")]
    # forward tilt meets 1X where It w² − Ip w² − kθ = 0 has no root (Ip > It): none
    assert fw == []
    tr = [x["speed_rpm"] for x in crossings if matched[x["branch"]] == "t"]
    assert len(tr) == 2 and tr[0] == pytest.approx(wt * 30 / np.pi, rel=1e-7)
    bw = [x["speed_rpm"] for x in crossings if matched[x["branch"]] == "b"]
    # backward tilt meets 1X at (It + Ip) Ω² = kθ; linear interpolation over 5 rad/s steps
    assert len(bw) == 1 and bw[0] == pytest.approx(np.sqrt(K_R / (IT + IP)) * 30 / np.pi, rel=2e-3)


# ROSS documentation, example_05_09_01 (Friswell, Penny, Garvey & Lees, "Dynamics of
# Rotating Machines", CUP 2010, Example 5.9.1): 1.5 m, 50 mm steel shaft in six
# Timoshenko elements, disks 280 mm and 350 mm by 70 mm at 0.5 m and 1.0 m,
# isotropic 1 MN/m bearings at the ends.  Natural frequencies in rad/s.
ROSS_0_RPM = [86.65811435, 86.65811435, 274.31285391, 274.31285391, 716.78631221, 716.78631221]
ROSS_4000_RPM = [85.389467, 87.7958637, 251.78460413, 294.71333087, 600.17936195, 827.07536193]


def friswell_591():
    return ambopt.parse_config(
        {
            "name": "friswell_5_9_1",
            "materials": {
                "steel": {
                    "density_kg_per_m3": 7810.0,
                    "youngs_modulus_Pa": 211e9,
                    "shear_modulus_Pa": 81.2e9,
                }
            },
            "rotor": {
                "sections": [
                    {
                        "length_m": 1.5,
                        "outer_diameter_m": 0.05,
                        "material": "steel",
                        "n_elements": 6,
                    }
                ]
            },
            "disks": [
                {
                    "node": 3,
                    "outer_diameter_m": 0.28,
                    "inner_diameter_m": 0.05,
                    "width_m": 0.07,
                    "material": "steel",
                },
                {
                    "node": 5,
                    "outer_diameter_m": 0.35,
                    "inner_diameter_m": 0.05,
                    "width_m": 0.07,
                    "material": "steel",
                },
            ],
            "bearings": [
                {"name": "L", "node": 1, "kyy_N_per_m": 1e6, "kzz_N_per_m": 1e6},
                {"name": "R", "node": 7, "kyy_N_per_m": 1e6, "kzz_N_per_m": 1e6},
            ],
        }
    )


def friswell_refined(n_elements: int):
    """Ex. 5.9.1 in ``n_elements`` elements (a multiple of 6): the disks stay at 0.5 m and
    1.0 m and the bearings at the ends (the meshes of benchmarks/modal.py and
    benchmarks/ross_compare.py)."""
    k = n_elements // 6
    over = {
        "rotor.sections.0.n_elements": n_elements,
        "disks.0.node": 2 * k + 1,
        "disks.1.node": 4 * k + 1,
        "bearings.1.node": n_elements + 1,
    }
    return ambopt.apply_overrides(friswell_591(), over)


@pytest.mark.parametrize("rpm,ref", [(0.0, ROSS_0_RPM), (4000.0, ROSS_4000_RPM)])
def test_friswell_example_591(rpm, ref):
    m = ambopt.modal_analysis(ambopt.build_system(friswell_591()), rpm, n_modes=10)
    lat = np.array([k == "lateral" for k in m.kinds])
    w = (m.natural_frequencies_hz * 2 * np.pi)[lat][:6]
    np.testing.assert_allclose(w, ref, rtol=1e-8)  # ROSS prints 9-10 digits; 5e-11 seen
    if rpm:
        assert list(np.array(m.whirl)[lat][:6]) == ["backward", "forward"] * 3
