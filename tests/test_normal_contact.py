"""The strip method of non-Hertzian normal contact (frogmbs.contact.normal; issue 8, items 3-5).

- Hertzian limit: for a parabolic gap (two smooth convex bodies) force, semi-axes and maximum pressure equal the
  exact Hertz solution (tolerance 2 %, the issue's; measured < 1e-4 %), over curvature ratios 0.02 .. 100;
- a patch cut short at an interruption of a surface carries less than the uncut patch, and more than half of it;
- two minima of the gap side by side (the stock rail's shoulder-to-crown contact jump): the force and the load
  centroid are continuous through the jump, where the deepest point's Hertz constant steps;
- the same on the real S1002 / 60E1 1:40 pair on plain track (the mechanism behind item 4's continuity);
- input errors: the scenario key names itself, the allowed values and the value.
"""

from __future__ import annotations

import numpy as np
import pytest

from frogmbs.contact.hertz import contact_semi_axes, hertz_constants
from frogmbs.contact.normal import NORMAL_MODELS, strip_contact
from frogmbs.errors import InputError

E, NU = 2.1e11, 0.28
A_WHEEL = 0.5 / 0.42  # longitudinal curvature sum of a 420 mm wheel on straight rail [1/m]


@pytest.mark.parametrize("model", ["strip_halfspace", "kik_piotrowski"])
@pytest.mark.parametrize("ratio", [0.02, 0.2, 1.0, 3.0, 20.0, 100.0])
@pytest.mark.parametrize("delta", [3e-5, 1.2e-4])
def test_hertzian_limit(ratio, delta, model):
    B = ratio * A_WHEEL
    k, a1, b1 = hertz_constants(2 * A_WHEEL, 2 * B, 0.0, E, NU, max_axis_ratio=500.0)
    N = float(k * delta ** 1.5)
    a, b = (float(v) for v in contact_semi_axes(N, a1, b1))
    s = np.linspace(-2.0 * b, 2.0 * b, 1601)
    r = strip_contact(s, B * s ** 2, A_WHEEL, delta, E, NU, model=model)
    assert r["force"] == pytest.approx(N, rel=0.02)
    assert r["a_eq"] == pytest.approx(a, rel=0.02)
    assert r["b_eq"] == pytest.approx(b, rel=0.02)
    assert r["p_max"] == pytest.approx(1.5 * N / (np.pi * a * b), rel=0.02)
    assert r["area"] == pytest.approx(np.pi * a * b, rel=0.02)
    # the patch is Hertz's ellipse: half-length a sqrt(1 - (s/b)^2)
    inside = np.abs(s) < 0.95 * b
    assert np.allclose(r["half_length"][inside], a * np.sqrt(1 - (s[inside] / b) ** 2), rtol=0.02)


def test_patch_cut_at_an_interruption_is_softer():
    """Item 5: the surface ends at the deepest point (wheel's last profile point, end of a rail part)."""
    B, delta = 1 / 0.6, 6e-5
    s = np.linspace(-0.02, 0.02, 4001)
    full = strip_contact(s, B * s ** 2, A_WHEEL, delta)
    gap = np.where(s < 0, np.inf, B * s ** 2)  # no surface for s < 0
    cut = strip_contact(s, gap, A_WHEEL, delta)
    assert 0.5 * full["force"] < cut["force"] < 0.9 * full["force"]
    assert 0.4 * full["area"] < cut["area"] < 0.6 * full["area"]  # about half the patch, re-calibrated
    # cutting further away from the deepest point removes less; there the re-calibrated (narrower) equivalent
    # ellipse can even raise the force a little (measured +1.2 %; docs/contact.md, limitations)
    gap2 = np.where(s < -0.5 * full["b_eq"], np.inf, B * s ** 2)
    cut2 = strip_contact(s, gap2, A_WHEEL, delta)
    assert cut["force"] < cut2["force"] < 1.03 * full["force"]


def test_force_continuous_where_the_deepest_point_jumps():
    """Two minima 10 mm apart with curvatures 1 : 4; the second one's depth e passes through zero."""
    B1, B2, d = 1 / 0.08, 4 / 0.08, 0.010
    s = np.linspace(-0.01, 0.02, 6001)
    delta = 6.5e-5
    out = []
    for e in np.linspace(-4e-6, 4e-6, 41):
        g = np.minimum(B1 * s ** 2, B2 * (s - d) ** 2 + e)
        g = g - g.min()
        out.append(strip_contact(s, g, A_WHEEL, delta))
    f = np.array([o["force"] for o in out])
    c = np.array([o["s_centroid"] for o in out])
    assert np.max(np.abs(np.diff(f))) < 0.03 * np.max(f)
    assert np.max(np.abs(np.diff(c))) < 0.1 * d
    # while the Hertz constant of the deepest point steps by a factor 0.78 at e = 0
    k1 = hertz_constants(2 * A_WHEEL, 2 * B1, 0.0)[0]
    k2 = hertz_constants(2 * A_WHEEL, 2 * B2, 0.0)[0]
    assert k2 / k1 < 0.8


@pytest.fixture(scope="module")
def plain_track_jump():
    from frogmbs import api
    from frogmbs.contact import tables as T
    from frogmbs.contact.hertz import wheel_longitudinal_curvature

    sc = api.load_scenario("scenarios/no12_main_facing.toml")
    pair = api.wheel_rail_pair(sc)
    cr = api.crossing(sc, pair)
    xs = np.array([cr.x_start - 0.6])
    ys = np.round(np.arange(-2e-3, 1e-3, 5e-5), 9)
    reach = T.contact_reach(pair, 0.015)
    surf = T._part_surfaces(cr, pair, xs, np.arange(-0.08, reach + 0.01, 2e-4))
    r = T.solve_sections(cr, pair, xs, ys, reach=reach, surf=surf)
    f, ref = T._strip_sections(pair, ys, r[8], r[0], surf, du_rail=2e-4, du_wheel=5e-4, reach=reach)
    k = hertz_constants(wheel_longitudinal_curvature(r[4][0, 0, 0], r[3][0, 0, 0]), r[5][0, 0, 0],
                        r[6][0, 0, 0])[0]
    return ys, r[1][0, 0, 0], k, f[2, 0, 0, 0], ref[0, 0, 0, 0]


def test_stock_rail_shoulder_to_crown_jump_on_plain_track(plain_track_jump):
    """S1002 on 60E1 1:40: the stock tread's deepest point jumps 10 mm from the gauge shoulder to the crown at a
    shift of about -0.25 mm, and its Hertz constant by 1.8. The strip force at the static approach and the
    load centroid move smoothly (steps of 0.05 mm in the shift)."""
    ys, lat_h, k_h, n_strip, lat_strip = plain_track_jump
    assert np.max(np.abs(np.diff(lat_h))) > 0.008 and np.max(k_h[1:] / k_h[:-1]) > 1.6  # the jump is there
    assert np.max(np.abs(np.diff(n_strip)) / n_strip[1:]) < 0.06
    assert np.max(np.abs(np.diff(lat_strip))) < 0.0008


def test_kik_piotrowski_patch_split_between_tread_and_flange_counts_once():
    """Issue 8: the tread/flange split is where the wheel profile is cut into two candidates, not an edge of a body.
    S1002 on 60E1 1:40, plain track, stock tread: the split moved onto the wheel point of the patch's deepest
    sample (both zones' levels then start at the same approach, so their forces add up directly) must give the
    force of the unsplit patch at every tabulated approach. Tolerance 1e-3, set before measuring: the closure's
    screen (KP_ACTIVE, 3.1e-4 of a force on the default frog) and the sampling (each zone now also holds the split's
    wheel interval). Each zone solved on its own counts such a patch about 1.99 times."""
    from frogmbs import api
    from frogmbs.contact import tables as T
    from frogmbs.contact.hertz import effective_modulus
    from frogmbs.contact.kik_piotrowski import kp_tables
    from frogmbs.contact.normal import DELTA_LEVELS, REF_LEVEL, normal_grid, strip_hertz_tables
    from frogmbs.contact.search import solve_contact_grid

    sc = api.load_scenario("scenarios/no12_main_facing.toml")
    pair = api.wheel_rail_pair(sc)
    cr = api.crossing(sc, pair)
    ys = np.round(np.arange(-0.7e-3, 0.61e-3, 1e-4), 9)
    reach = T.contact_reach(pair, 0.015)
    u = np.arange(-0.08, reach + 0.01, 2e-4)
    surf = T._part_surfaces(cr, pair, np.array([cr.x_start - 0.6]), u)
    tr = pair.track
    uw, dr, slope, curv, i_split = pair.wheel_arrays(5e-4)
    hz, xg0, dxg = strip_hertz_tables()
    side = np.array([0, 1, 1], dtype=np.int64)

    def grid(isp, jy):
        y = ys[jy:jy + 1]
        r = solve_contact_grid(surf, side, float(u[0]), 2e-4, np.arange(1), y, uw, dr, slope, curv, isp,
                               pair.wheel_offset, tr.nominal_radius, 0.5 * tr.gauge, 12, 5)
        f, ref = normal_grid(surf, side, float(u[0]), 2e-4, y, np.ascontiguousarray(r[8]),
                             np.ascontiguousarray(r[0]), uw, dr, slope, isp, pair.wheel_offset, tr.nominal_radius,
                             0.5 * tr.gauge, DELTA_LEVELS, REF_LEVEL, effective_modulus(tr.young, tr.poisson), 2, hz,
                             xg0, dxg, 2e-3, np.ones((1, 1)), 2, kp_tables())
        return r, f[:, 0, :, 0, 0], ref[:, 0, :, 0, 0]

    checked = 0
    for jy in range(ys.size):
        r, f0, _ = grid(i_split, jy)
        assert np.all(f0[:, 0] > 0)  # the tread patch (the flange, 1.4-2.3 mm up, is its own candidate)
        i = int(np.argmin(np.abs(uw - (-r[1][0, 0, 0, 0] - pair.wheel_offset))))
        _, f1, ref1 = grid(i, jy)
        if ref1[8, 0] != ref1[8, 1]:
            continue  # the deepest sample lies between two wheel points: the zones' levels differ
        checked += 1
        assert np.all(f1 > 0)  # both zones carry part of the patch
        np.testing.assert_allclose(f1.sum(axis=1), f0[:, 0], rtol=1e-3)
    assert checked >= 3


def test_unknown_normal_model_is_refused():
    from frogmbs.errors import ScenarioError
    from frogmbs.io.scenario import scenario_from_dict

    assert NORMAL_MODELS == ("hertz", "strip", "strip_halfspace", "kik_piotrowski")
    assert scenario_from_dict({"contact": {"normal_model": "strip"}}).contact.normal_model == "strip"
    assert scenario_from_dict({"contact": {"normal_model": "strip_halfspace"}}).contact.normal_model == \
        "strip_halfspace"
    with pytest.raises(ScenarioError) as e:
        scenario_from_dict({"contact": {"normal_model": "kp"}})
    msg = str(e.value)
    assert "normal_model" in msg and "hertz" in msg and "strip" in msg and "'kp'" in msg
    from frogmbs.contact.normal import check_normal_model

    assert scenario_from_dict({"contact": {"normal_model": "kik_piotrowski"}}).contact.normal_model == \
        "kik_piotrowski"
    with pytest.raises(InputError, match="normal_model must be one of 'hertz', 'strip', 'strip_halfspace', "
                                         "'kik_piotrowski', got 'x'"):
        check_normal_model("x")
    with pytest.raises(InputError, match="model must be one of"):
        strip_contact([0.0, 1.0], [0.0, 0.0], 1.0, 1e-5, model="kp")
    with pytest.raises(InputError, match="delta"):
        strip_contact([0.0, 1.0], [0.0, 0.0], 1.0, 0.0)


@pytest.fixture(scope="module")
def mbench_module():
    import importlib.util
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    if not (root.parent / "shared" / "reference" / "profiles" / "MBench_UIC60_v3.prr").is_file():
        pytest.skip("../shared/reference/profiles (Manchester benchmark profiles) not found")
    spec = importlib.util.spec_from_file_location("bench_mbench_normal", root / "bench" / "bench_mbench_normal.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def mbench(mbench_module):
    mod = mbench_module
    pair = mod.mbench_pair()
    return {y: (ref, mod.solve(pair, y * 1e-3)) for y, ref in mod.CONTACT_A22_RIGHT.items()}


def test_manchester_centred_within_the_published_accuracy_of_the_kp_method(mbench, mbench_module):
    """Manchester benchmark A-2.2, centred wheelset (y = 0, no yaw: the same problem as CONTACT's), 10 kN: the
    strip method's approach, maximum pressure and patch area agree with CONTACT's exact solution within the
    accuracy the method's published implementations reach on the same example: CONTACT's
    ``examples/mbench_a22_kpec.ref_out`` (cases 1, 4 and 7: KPEC, ANALYN and the exact solution), tolerance per
    quantity the larger deviation of KPEC and ANALYN (approach 15.8 %, p_max 30.8 %, area 5.2 %;
    ``bench_mbench_normal.published_tolerance``, set from the source before the comparison). Hertz at the deepest
    point fails it (area -14 %). Not met by "strip", and so not asserted for it: y = 0.5 mm (crown and shoulder in
    one patch: approach +19.5 % against 5.5 %, p_max -37 % against 12.3 %); nor by the "strip_halfspace" model at
    y = 0 (area -5.8 %); "kik_piotrowski" meets both (next test); y = 5.0 mm is not comparable (the benchmark's 12 mrad yaw, left out of our gap, changes the exact
    solution itself by 13 %). docs/contact.md has the table."""
    mod = mbench_module
    (ap, pm, nc), r = mbench[0.0]
    tol = mod.published_tolerance(0.0)
    assert r["patches"] == 1
    assert abs(r["approach"] / (ap * 1e-3) - 1) <= tol["approach"]
    assert abs(r["p_max"] / (pm * 1e6) - 1) <= tol["p_max"]
    assert abs(r["area"] / (nc * 0.04e-6) - 1) <= tol["area"]
    # the criterion discriminates: Hertz's ellipse at the deepest point is outside it
    assert abs(r["hertz"]["area"] / (nc * 0.04e-6) - 1) > tol["area"]


@pytest.fixture(scope="module")
def mbench_kp(mbench_module):
    mod = mbench_module
    pair = mod.mbench_pair()
    return {y: (mod.CONTACT_A22_RIGHT[y], mod.solve(pair, y * 1e-3, model="kik_piotrowski")) for y in (0.0, 0.5)}


@pytest.mark.parametrize("y", [0.0, 0.5])
def test_manchester_kik_piotrowski_within_the_published_accuracy(mbench_kp, mbench_module, y):
    """The same published example and tolerances (``bench_mbench_normal.published_tolerance``: the larger deviation
    of CONTACT's KPEC and ANALYN from its exact solution, per quantity; set from the source before any of these
    numbers was computed) for normal model "kik_piotrowski" (Kik & Piotrowski's load condition with the centre-line
    closure, frogmbs.contact.kik_piotrowski), centred (y = 0: approach 15.8 %, p_max 30.8 %, area 5.2 %) and at
    y = 0.5 mm, where the rail's crown and shoulder form one patch (approach 5.5 %, p_max 12.3 %, area 18.1 %),
    which "strip" and "strip_halfspace" miss (approach +19.5 / +11.1 %, p_max -37 / -25 %). No tolerance is
    loosened; y = 5.0 mm stays out (the benchmark's 12 mrad yaw, left out of our gap)."""
    (ap, pm, nc), r = mbench_kp[y]
    tol = mbench_module.published_tolerance(y)
    assert abs(r["approach"] / (ap * 1e-3) - 1) <= tol["approach"]
    assert abs(r["p_max"] / (pm * 1e6) - 1) <= tol["p_max"]
    assert abs(r["area"] / (nc * 0.04e-6) - 1) <= tol["area"]


def test_kik_piotrowski_closure_adds_the_second_well():
    """A second well of the gap 9 um above the deepest point, 8 mm away, at an approach of 20 um: the load
    condition's patch (the virtual-penetration threshold ``eps_b delta``) does not reach it; the centre-line closure
    lets it carry (the deformed gap ``g + u - delta`` closes there): the fixed point converges, the force and the
    patch grow, the load centroid moves towards the second well, and the force is closer to the exact half-space
    solution of the same gap (frogmbs.contact.halfspace) than without the closure, within the 10 % asked of the
    method (tests/test_strip_vs_halfspace.py). Where no second well is within reach, the closure changes nothing
    (the same gap with the second well 40 um up)."""
    from frogmbs.contact.halfspace import solve_normal

    s = np.linspace(-0.004, 0.014, 721)
    delta = 2e-5

    def gap(s, depth):
        return np.minimum(s ** 2 / (2 * 0.3), (s - 0.008) ** 2 / (2 * 0.3) + depth)

    near = strip_contact(s, gap(s, 9e-6), A_WHEEL, delta, model="kik_piotrowski")
    load = strip_contact(s, gap(s, 9e-6), A_WHEEL, delta, model="kik_piotrowski_load")
    assert near["closure_status"] > 0
    assert near["force"] > load["force"] and near["area"] > load["area"]
    assert near["s_centroid"] > load["s_centroid"] + 5e-4
    h = 1e-4
    sg = np.arange(-0.004, 0.0125, h) + 0.5 * h
    xg = (np.arange(-40, 40) + 0.5) * h
    hs = solve_normal(A_WHEEL * xg[:, None] ** 2 + gap(sg, 9e-6)[None, :], h, h, delta, rtol=1e-7)
    assert hs.converged
    assert abs(near["force"] / hs.force - 1) < abs(load["force"] / hs.force - 1)
    assert near["force"] == pytest.approx(hs.force, rel=0.10)
    far = strip_contact(s, gap(s, 4e-5), A_WHEEL, delta, model="kik_piotrowski")
    far_load = strip_contact(s, gap(s, 4e-5), A_WHEEL, delta, model="kik_piotrowski_load")
    # (at the ellipse's edge the load condition's patch and the deformed gap agree only to the sampling: the
    # closure adds a sliver there, measured force +8e-6, area +2.5e-4, the same as for a single parabola)
    assert far["closure_status"] >= 0
    assert far["force"] == pytest.approx(far_load["force"], rel=1e-4)
    assert far["area"] == pytest.approx(far_load["area"], rel=1e-3)


def test_unconverged_closure_is_an_error_naming_the_candidate():
    from frogmbs.contact.tables import _check_closure
    from frogmbs.errors import ContactError

    st = np.zeros((3, 2, 4, 5))
    st[2, 0, 3, 1] = -1.0
    with pytest.raises(ContactError, match=r"nose_tread at x = 0\.3000 m, y = -1\.00 mm \(1 candidate"):
        _check_closure(st, np.array([0.0, 0.1, 0.2, 0.3]), np.array([-2e-3, -1e-3, 0.0, 1e-3, 2e-3]))
    _check_closure(np.abs(st), np.zeros(4), np.zeros(5))


def test_manchester_benchmark_against_contact(mbench):
    """Manchester contact benchmark A-2.2 (S1002 / UIC60 1:40, 10 kN, y = 0 .. 6 mm), against CONTACT's exact
    half-space solution. The benchmark states no tolerance; the bounds here were set after the first measurement
    (docs/contact.md has the table): a regression guard, not a published criterion. Away from the two contact
    jumps (y = 0.5 and 5.0 mm) approach, maximum pressure and area are within 10 % (measured <= 9 %); everywhere
    the approach is within 20 % and the strip's area is closer to CONTACT's than Hertz's (RMS 5 % vs 20 %).
    The method alone, against the exact half-space solution on the same gap: bench/bench_halfspace_normal.py and
    docs/contact.md; the published accuracy of the method (CONTACT's KPEC and ANALYN on this benchmark) is the next
    test's bound."""
    err = {"strip": [], "hertz": []}
    for y, ((ap, pm, nc), r) in mbench.items():
        area = nc * 0.04e-6
        assert r["approach"] == pytest.approx(ap * 1e-3, rel=0.20), y
        if y not in (0.5, 5.0):
            assert r["approach"] == pytest.approx(ap * 1e-3, rel=0.10), y
            assert r["p_max"] == pytest.approx(pm * 1e6, rel=0.10), y
            assert r["area"] == pytest.approx(area, rel=0.10), y
        err["strip"].append(r["area"] / area - 1)
        err["hertz"].append(r["hertz"]["area"] / area - 1)
    rms = {k: float(np.sqrt(np.mean(np.square(v)))) for k, v in err.items()}
    assert rms["strip"] < 0.5 * rms["hertz"], rms
