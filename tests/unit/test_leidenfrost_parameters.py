"""The Leidenfrost state's (R, F, f) and the box of a case (granular.leidenfrost_parameters), against
the paper's geometry and the scene that builds its box from them."""
import numpy as np
import pytest

from granular import leidenfrost_parameters as lp
from granular.closures import NU_C


@pytest.mark.parametrize("R,f,r,N,aspect,H", [(289.3066, 0.5543, 0.98815, 10000, 1.5625, 156.25),
                                               (360.0, 0.433, 0.992, 7500, 3.0, 212.13)])
def test_box_for_case_reproduces_paper_geometry(R, f, r, N, aspect, H):
    box = lp.box_for_case(R, f, r, N)
    assert box["H"] == pytest.approx(H, rel=1e-4)
    # the paper's N gives back the paper's aspect ratio (to the rounding of its printed f)
    assert box["aspect"] == pytest.approx(aspect, rel=2e-3)
    # the box holds N disks at area fraction f nu_c, and its (R, f) are the case's
    assert N * np.pi / 4 / (box["H"] * box["L"]) == pytest.approx(f * NU_C, rel=1e-12)
    assert lp.disks_for_box(f, box["H"], box["L"]) == N
    p = lp.hydro_parameters(box["H"], r, 1.0, 1.0, box["nu"])
    assert p["R"] == pytest.approx(R, rel=1e-12)
    assert p["f"] == pytest.approx(f, rel=1e-12)


def test_F_is_gravity_over_the_wall_temperature_and_a_box_needs_inelastic_collisions():
    # F = m g H / T_b: doubling T_b halves it; the box of r = 1 (no heat loss) does not exist
    assert lp.gravity_parameter(0.5, 100.0, 2.0) == pytest.approx(25.0)
    assert lp.hydro_parameters(100.0, 0.99, 0.5, 4.0, 0.4)["F"] == pytest.approx(12.5)
    with pytest.raises(ValueError, match="restitution"):
        lp.box_for_case(20.0, 0.4, 1.0, 300)
    with pytest.raises(ValueError, match="f = nu_mean/nu_c"):
        lp.box_for_case(20.0, 1.2, 0.99, 300)


def test_the_scene_builds_the_box_of_its_case():
    from granular.scenes import make_scene

    R, f, r, N = 20.0, 0.433, 0.99, 300
    scene = make_scene("leidenfrost", R=R, f=f, r=r, N=N, F=0.14, collisions=10, equilibrate=1)
    box = lp.box_for_case(R, f, r, N)
    assert (scene.Ly, scene.Lx) == (box["H"], box["L"])
    by_aspect = make_scene("leidenfrost", R=R, f=f, r=r, aspect=box["aspect"], F=0.14, collisions=10, equilibrate=1)
    assert by_aspect.p["N"] == N
