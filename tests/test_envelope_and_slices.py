"""Geometry defects of issue 8: the exact wheel-circle envelope, one envelope for the report and the tables,
single-part slice sets, and the gauge point from a checked plain-rail slice."""

from pathlib import Path

import numpy as np
import pytest

from frogmbs.contact.analysis import contact_along_frog
from frogmbs.contact.search import wheel_circle_envelope
from frogmbs.contact.tables import ABSENT_DZ, build_contact_table
from frogmbs.errors import InputError
from frogmbs.geometry.profiles import rail_60e1
from frogmbs.geometry.slices import SliceCrossing
from frogmbs.io.profiles_io import SliceSet, read_slcs


def test_envelope_is_the_exact_circle():
    # one tall row at x = 0: every other row sees the wheel's circle through it, r - sqrt(r^2 - x^2) below;
    # the parabola x^2 / (2 r) differs by x^4 / (8 r^3) = 0.17 mm at x = 0.1 m
    r = 0.42
    xs = np.linspace(-0.15, 0.15, 301)
    dz = np.full((1, xs.size, 1), -0.04)
    dz[0, 150, 0] = 0.0
    out, src = wheel_circle_envelope(xs, dz, np.full_like(dz, r), 0.2)
    exact = -(r - np.sqrt(r * r - xs ** 2))
    m = exact > -0.04
    np.testing.assert_allclose(out[0, m, 0], exact[m], atol=1e-12)
    assert np.all(src[0, m, 0] == 150)


def _envelope_by_definition(xs, dz, radius, reach):
    """dz_eff = max over the rows within reach of dz_k - (r - sqrt(r^2 - d^2)), the row itself first, the
    first row that is strictly higher next (the kernel's order), evaluated without any shortcut."""
    nc, nx, ny = dz.shape
    out, src = dz.copy(), np.empty(dz.shape, dtype=np.int64)
    for c in range(nc):
        for i in range(nx):
            for j in range(ny):
                r = max(radius[c, i, j], 0.1)
                best, bk = dz[c, i, j], i
                for k in range(nx):
                    d = xs[k] - xs[i]
                    q = r * r - d * d
                    if abs(d) > reach or q <= 0.0:
                        continue
                    v = dz[c, k, j] - (r - np.sqrt(q))
                    if v > best:
                        best, bk = v, k
                out[c, i, j], src[c, i, j] = best, bk
    return out, src


def test_envelope_kernel_is_bit_equal_to_its_definition():
    # the kernel skips rows that are no higher than the best so far (the circle's drop is never negative): the
    # result must be the definition's to the last bit, ties and repeated heights included
    rng = np.random.default_rng(3)
    xs = np.sort(np.round(rng.uniform(-0.3, 0.3, 60), 4))
    xs = np.unique(xs)
    dz = rng.normal(0.0, 2e-3, (3, xs.size, 4))
    dz[:, ::7] = dz[:, 3:4]  # equal heights on several rows
    dz[1, 10:20] = ABSENT_DZ
    radius = rng.uniform(0.05, 0.5, dz.shape)
    out, src = wheel_circle_envelope(xs, dz, radius, 0.15)
    ref, ref_src = _envelope_by_definition(xs, dz, radius, 0.15)
    assert np.array_equal(out, ref) and np.array_equal(src, ref_src)
    assert np.any(src != np.arange(xs.size)[None, :, None])  # the envelope moved contacts


def test_report_and_tables_share_the_envelope(pair, no12):
    # the contact report (transfers, Figure 1) and the tables (dynamics) must see the same wheel at the nose point
    tab = build_contact_table(no12, pair, y_max=0.004, dy=0.001)
    shifts = tab.y  # the same rows and shifts: the same rigid solutions (the roll iteration starts per shift)
    rep = contact_along_frog(no12, pair, shifts, x=tab.x)
    for j in range(shifts.size):
        for c in range(tab.dz.shape[0]):
            present = tab.dz[c, :, j] > ABSENT_DZ / 2
            np.testing.assert_allclose(rep.dz[j, c, present], tab.dz[c, present, j], rtol=0, atol=1e-12)
            assert np.all(np.isnan(rep.dz[j, c, ~present]))
            np.testing.assert_allclose(rep.cand_u_wheel[j, c, present], tab.u_wheel[c, present, j], rtol=0,
                                       atol=1e-12)
    # just before the actual nose point the bare section has no nose, but the wheel's circle already rests on the
    # nose tip ahead of its axle: there the report shows the nose as the tables do
    j3 = int(np.argmin(np.abs(shifts - 0.003)))
    bare = contact_along_frog(no12, pair, shifts[j3:j3 + 1], x=tab.x, wheel_filter=False)
    k = int(np.argmin(np.abs(tab.x - (no12.x_nose_point - 1e-4))))
    assert np.all(np.isnan(bare.dz[0, 4:, k]))
    assert np.nanmax(rep.dz[j3, 4:, k]) == pytest.approx(np.nanmax(rep.dz[j3, 4:, k + 1]), abs=1e-6)


def _rail_slice(lift=0.0, shift=0.0):
    r = rail_60e1()
    return (np.asarray(r.u) + shift, np.asarray(r.z) + lift)


def _two_part_slice(flangeway=0.046):
    """A nose (a rail head) and a wing (a rail head one flangeway plus a head width to the field side)."""
    nose_u, nose_z = _rail_slice()
    wing_u, wing_z = _rail_slice(shift=0.075 + flangeway)
    return (np.concatenate((nose_u, wing_u)), np.concatenate((nose_z, wing_z)))


def _slice_set(profiles, positions, name="synthetic"):
    pos = np.asarray(positions, dtype=float)
    return SliceSet(positions=pos, profiles=tuple(profiles), features=None, source=Path(f"{name}.slcs"), name=name,
                    files=tuple(Path(f"{name}_{k + 1}.txt") for k in range(len(profiles))))


def test_single_part_slice_set_has_no_fake_transfer(pair):
    # one rail part rising 3 mm over 0.4 m around x = 0: no wing/nose split, so no transfer (the old code named the
    # part 'wing' before x = 0 and 'nose' after, and reported a transfer with NaN jumps at x = 0)
    xs = np.linspace(-0.6, 0.6, 13)
    lifts = np.clip((xs + 0.2) / 0.4, 0.0, 1.0) * 0.003
    sc = SliceCrossing(_slice_set([_rail_slice(lift=h) for h in lifts], xs))
    assert sc.x_nose is None
    sec = sc.sections(np.array([-0.3, 0.0, 0.3]), sc.u)
    assert np.all(sec["nose"] < -0.5) and np.all(np.any(sec["wing"] > -0.5, axis=1))
    rep = contact_along_frog(sc, pair, [0.0], x=np.arange(-0.5, 0.5, 0.01))
    t = rep.transfers[0]
    assert t.transfer_x_m is None and t.jump_lateral_m is None and t.nose_candidate is None
    assert np.all(np.isnan(rep.dz[0, 4:]))


def test_gauge_point_from_a_checked_plain_slice():
    # first slice a two-part section, then plain rail: the gauge point comes from the plain slice (the old code
    # took the first slice and placed the crossing tens of millimetres sideways)
    plain = _rail_slice(shift=0.010)
    sc = SliceCrossing(_slice_set([_two_part_slice(), plain, plain], [-1.0, -0.5, 0.0]))
    assert sc.plain_slice == 1
    assert sc.gauge_y == pytest.approx(0.010, abs=1e-6)
    assert sc.top_z == pytest.approx(0.0, abs=1e-12)


def test_no_plain_slice_is_a_clear_error(shared_reference):
    with pytest.raises(InputError, match=r"no slice is a plain running rail.*slice 1 \(cross\+wing_11\.prr, "
                                         r"x = 0 m\).*2 rail parts"):
        SliceCrossing(read_slcs(shared_reference / "crossings" / "cross+wing.slcs"))
    narrow = _rail_slice()
    keep = narrow[0] < 0.02  # a 20 mm wide bar is not a running-rail head
    with pytest.raises(InputError, match=r"slice 1 \(synthetic_1\.txt.*head width"):
        SliceCrossing(_slice_set([(narrow[0][keep], narrow[1][keep])] * 2, [0.0, 1.0]))


def test_uk_crossing_gauge_point_unchanged(shared_reference):
    # the real crossing starts with plain rail: its gauge point is where the old code put it (to the vertex spacing)
    sc = SliceCrossing(read_slcs(shared_reference / "crossings" / "uk_crossing.slcs"))
    assert sc.plain_slice == 0
    assert sc.gauge_y == pytest.approx(-0.03500229869, abs=2e-5)
