"""Materials library and Hertz closed forms against published values (theory §2, 3.4)."""
import math

import pytest

from lifepredict.errors import InputError
from lifepredict.physics.hertz import line_contact, sphere_on_flat
from lifepredict.physics.materials import effective_modulus_mpa, get_material, material_names, resolve_material


def test_library_has_required_materials():
    for name in ("si3n4", "steel", "steel-200", "brass", "wc", "dlc", "ptfe", "zro2"):
        assert name in material_names()
    assert get_material("si3n4").e_mpa == 304e3 and get_material("si3n4").nu == 0.24
    assert get_material("Steel-200").e_mpa == 200e3


def test_hertz_si3n4_initial_state():
    # theory §3.4 / Issue: a0 = 9.04 um, p_max = 1.169 GPa for 200 mN, RP = 0.794 mm.
    si = get_material("si3n4")
    h = sphere_on_flat(0.2, 0.794, effective_modulus_mpa(si, si))
    assert h.a_mm * 1e3 == pytest.approx(9.04, abs=0.005)     # 3 significant digits given
    assert h.p_max_mpa == pytest.approx(1169.0, abs=0.5)
    assert h.approach_mm == pytest.approx(h.a_mm**2 / 0.794)


def test_ptfe_reproduces_point_a_modulus():
    # Point A (theory §4): Pi_s = 0.349 with FN 0.2 N, RP 0.794, kD 92e-8, s 0.55 => Ec ~ 2.02 GPa.
    ec = effective_modulus_mpa(get_material("ptfe"), get_material("steel"))
    pi_s = math.sqrt(0.2 / (ec**2 * 0.794 * 92e-8 * 0.55))
    assert pi_s == pytest.approx(0.349, rel=0.01)


def test_line_contact_force_balance():
    h = line_contact(10.0, 3.0, 1e5)
    # integral of the semi-elliptical pressure = pi/2 * p_max * b must equal the load per length
    assert math.pi / 2 * h.p_max_mpa * h.b_mm == pytest.approx(10.0, rel=1e-12)


@pytest.mark.parametrize("kwargs", [dict(name="unobtainium"), dict(e_mpa=1e5), dict(e_mpa=-1, nu=0.3),
                                    dict(e_mpa=1e5, nu=0.5), dict(e_mpa=float("nan"), nu=0.3),
                                    dict(name="steel", e_mpa=1e5, nu=0.3)])
def test_bad_materials_rejected(kwargs):
    with pytest.raises(InputError):
        resolve_material(**kwargs)
