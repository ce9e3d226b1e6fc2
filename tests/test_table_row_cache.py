"""Reuse of contact-table rows across designs (frogmbs.contact.tables row cache, FrogGeometry.section_keys): a table
built from stored rows must be bit-equal to one built from scratch, and only rows whose surfaces are the same may
share their solution."""

import numpy as np
import pytest

from frogmbs.contact import tables
from frogmbs.contact.tables import build_contact_table
from frogmbs.geometry.frog import FrogDesign, FrogGeometry

# a coarse strip table: every field of the strip model, about 70 rows (the test stays fast)
KW = dict(dx=0.05, dx_far=0.1, dx_fine=0.01, normal_model="strip")
WING = (1.2e-3, 1.6e-3, 2.0e-3, 2.4e-3, 2.9e-3, 3.4e-3, 3.9e-3, 4.35e-3, 4.8e-3)
NOSE = (2.9e-3, 2.3e-3, 1.8e-3, 1.25e-3, 0.85e-3, 0.35e-3)


def _fields(tab):
    out = {k: v for k, v in vars(tab).items() if k != "meta"}
    meta = dict(tab.meta)
    meta.pop("build_time_s")
    out["meta"] = repr(meta)
    return out


def _assert_bit_equal(a, b):
    fa, fb = _fields(a), _fields(b)
    assert fa.keys() == fb.keys()
    for k in fa:
        if isinstance(fa[k], np.ndarray):
            assert fa[k].shape == fb[k].shape and fa[k].dtype == fb[k].dtype, k
            assert np.array_equal(fa[k], fb[k], equal_nan=True), k
        else:
            assert fa[k] == fb[k] or (fa[k] != fa[k] and fb[k] != fb[k]), k


@pytest.fixture()
def fresh_cache(monkeypatch):
    tables.clear_row_cache()
    yield
    tables.clear_row_cache()


def test_table_from_stored_rows_equals_the_table_built_from_scratch(pair, fresh_cache, monkeypatch):
    base = FrogGeometry(FrogDesign(), pair.rail_top)
    wing = FrogGeometry(FrogDesign(wing_lifts=WING), pair.rail_top)
    nose = FrogGeometry(FrogDesign(nose_heights=NOSE), pair.rail_top)
    # warm the cache with the base design, then build the others: rows outside their changed key sections come
    # from the store, rows inside them must be solved anew (a key that missed a design value would reuse them)
    build_contact_table(base, pair, **KW)
    warm = {name: build_contact_table(cr, pair, **KW) for name, cr in (("wing", wing), ("nose", nose))}
    assert tables._ROW_CACHE  # the cache was used
    monkeypatch.setattr(tables, "ROW_CACHE_BYTES", 0)
    tables.clear_row_cache()
    for name, cr in (("wing", wing), ("nose", nose)):
        _assert_bit_equal(warm[name], build_contact_table(cr, pair, **KW))
    # and the designs' tables really differ from the base one (the comparison above can fail)
    assert not np.array_equal(warm["wing"].dz[2:4], build_contact_table(base, pair, **KW).dz[2:4])


def test_rows_reused_across_a_wing_change_are_those_outside_the_wing_key_sections(pair):
    base = FrogGeometry(FrogDesign(), pair.rail_top)
    wing = FrogGeometry(FrogDesign(wing_lifts=WING), pair.rail_top)
    x = np.linspace(-1.0, 2.0, 301)
    u = np.arange(-0.08, 0.09, 2e-4)
    same = np.array([a == b for a, b in zip(base.section_keys(x, u), wing.section_keys(x, u))])
    # the lifts change only between the throat (key A, lift 0) and key K (lift_end): elsewhere the keys agree
    inside = (x > base.wing_key_x[0]) & (x < base.wing_key_x[-1])
    assert np.array_equal(same, ~inside)
    sa, sb = base.sections(x, u), wing.sections(x, u)
    rows_equal = np.all(sa["wing"] == sb["wing"], axis=1) & np.all(sa["nose"] == sb["nose"], axis=1)
    assert np.all(rows_equal[same])  # equal keys: bit-equal rows
    wing_on_grid = np.any(sa["wing"] > -0.5, axis=1)  # beyond, the wing has left the grid: equal rows, other keys
    assert not np.any(rows_equal[inside & wing_on_grid]) and np.sum(inside & wing_on_grid) > 100
    # a nose change keeps the wing rows and the rows without a nose
    nose = FrogGeometry(FrogDesign(nose_heights=NOSE), pair.rail_top)
    same_n = np.array([a == b for a, b in zip(base.section_keys(x, u), nose.section_keys(x, u))])
    assert np.all(same_n[x < base.x_nose_point])
    assert not np.any(same_n[(x >= base.x_nose_point) & (x < base.nose_key_x[-1])])
    sn = nose.sections(x, u)  # (beyond key H the interpolated lowering differs in its last bits: other keys)
    assert all(np.array_equal(sa[p][same_n], sn[p][same_n]) for p in ("wing", "nose"))
    # another u grid or another machining radius is another key
    assert base.section_keys(x[:1], u)[0] != base.section_keys(x[:1], u[:-1])[0]
    other = FrogGeometry(FrogDesign(nose_top_radius=0.02), pair.rail_top)
    assert base.section_keys(x[-1:], u)[0] != other.section_keys(x[-1:], u)[0]


def test_row_cache_stays_within_its_byte_bound(pair, fresh_cache, monkeypatch):
    base = FrogGeometry(FrogDesign(), pair.rail_top)
    ref = build_contact_table(base, pair, **KW)
    row = next(iter(tables._ROW_CACHE.values()))[0].nbytes
    monkeypatch.setattr(tables, "ROW_CACHE_BYTES", 10 * row)
    tables.clear_row_cache()
    tab = build_contact_table(FrogGeometry(FrogDesign(wing_lifts=WING), pair.rail_top), pair, **KW)
    assert len(tables._ROW_CACHE) == 10
    assert tables._ROW_CACHE_SIZE[0] == sum(v[0].nbytes for v in tables._ROW_CACHE.values()) <= 10 * row
    _assert_bit_equal(ref, build_contact_table(base, pair, **KW))
    assert tab.x.size > 10


def test_tables_built_in_threads_equal_the_serial_ones(pair, fresh_cache, monkeypatch):
    # a Dask worker may run several evaluations in threads of one process: they share the caches; with a small
    # bound (evictions while other threads read) every table must still be the serial one, bit for bit
    from concurrent.futures import ThreadPoolExecutor

    designs = [FrogDesign(), FrogDesign(wing_lifts=WING), FrogDesign(nose_heights=NOSE),
               FrogDesign(wing_lifts=WING, nose_heights=NOSE)]
    serial = [build_contact_table(FrogGeometry(d, pair.rail_top), pair, **KW) for d in designs]
    row = next(iter(tables._ROW_CACHE.values()))[0].nbytes
    monkeypatch.setattr(tables, "ROW_CACHE_BYTES", 40 * row)
    tables.clear_row_cache()
    with ThreadPoolExecutor(4) as pool:
        threaded = list(pool.map(lambda d: build_contact_table(FrogGeometry(d, pair.rail_top), pair, **KW),
                                 designs * 2))
    for i, tab in enumerate(threaded):
        _assert_bit_equal(serial[i % len(designs)], tab)
    assert tables._ROW_CACHE_SIZE[0] <= 40 * row


def test_kik_piotrowski_candidates_from_the_memo_equal_those_solved_anew(pair, fresh_cache, monkeypatch):
    # the candidate memo (tables.CAND_MEMO_ENTRIES, normal.normal_grid_memo) reuses a candidate's solution where its
    # sampled gap is bit-equal to one solved before: within a table and across designs. With the row cache off every
    # row goes through the kernel, so the memo alone does the reuse. A memo keyed on anything less than the whole
    # gap (the candidate's place in the table, its rail part, the rigid contact) would hand the base design's wing
    # candidates to the wing design, whose wing candidates all differ: the comparison with the tables solved anew
    # fails then.
    monkeypatch.setattr(tables, "ROW_CACHE_BYTES", 0)
    kw = dict(KW, normal_model="kik_piotrowski", y_max=0.003)
    designs = {"base": FrogDesign(), "wing": FrogDesign(wing_lifts=WING)}
    monkeypatch.setattr(tables, "CAND_MEMO_ENTRIES", 0)
    tables.clear_candidate_memo()
    fresh = {k: build_contact_table(FrogGeometry(d, pair.rail_top), pair, **kw) for k, d in designs.items()}
    assert not tables.CAND_MEMO_STATS.any()  # off: every candidate solved
    _, iw, ib = np.intersect1d(fresh["wing"].x, fresh["base"].x, return_indices=True)
    kw_, kb = fresh["wing"].k_levels[:, 2:4, iw], fresh["base"].k_levels[:, 2:4, ib]
    carrying = np.isfinite(fresh["wing"].patch_area[2:4, iw])
    assert np.sum((kw_ != kb).any(axis=0) & carrying) > 0.5 * carrying.sum()  # the wing candidates changed
    for entries in (100_000, 1):  # one generation for both tables; a new generation at every kernel call
        monkeypatch.setattr(tables, "CAND_MEMO_ENTRIES", entries)
        tables.clear_candidate_memo()
        _assert_bit_equal(fresh["base"], build_contact_table(FrogGeometry(designs["base"], pair.rail_top), pair, **kw))
        before = tables.CAND_MEMO_STATS.copy()
        _assert_bit_equal(fresh["wing"], build_contact_table(FrogGeometry(designs["wing"], pair.rail_top), pair, **kw))
        hits_new, hits_old, solved = tables.CAND_MEMO_STATS - before
        # the wing design took some of its candidates from the base design's (stock, nose: 38.9 % on this coarse
        # table, 28 % in bench/bench_contact.py's sequence of wing designs)
        assert hits_new + hits_old > 0.05 * (hits_new + hits_old + solved)
        assert (hits_old > 0) == (entries == 1)


def test_kik_piotrowski_stock_rail_from_its_roll_nodes_within_half_a_percent(pair, monkeypatch):
    # "kik_piotrowski": the stock rail (prismatic) is a function of the shift and the wheelset roll alone, solved at
    # roll nodes and interpolated (tables._stock_by_roll). Tolerance 0.5 % of a force (above 1 kN), set before
    # measuring: a tenth of item 4's x-step criterion and of the method's published agreement with CONTACT (5.2-5.5 %
    # on the Manchester example). The rolls at y = 0 span the stock's shoulder-to-crown jump (the force steps more
    # than 10 % there): interpolating across it without the nodes' acceptance test misses by several per cent.
    from frogmbs.contact.search import side_touch_heights

    du_rail, du_wheel = 2e-4, 5e-4
    reach = tables.contact_reach(pair, 0.015, du_wheel)
    u = np.arange(-0.08, reach + 0.01, du_rail)
    stock = np.asarray(pair.rail_top(u), dtype=float)
    stock[~np.isfinite(stock)] = -1.0
    ys = np.array([0.0, 0.003])
    rng = np.random.default_rng(8)
    roll = np.stack([rng.uniform(-6e-4, 3.6e-4, 60), rng.uniform(-4.3e-4, 5.5e-4, 60)], axis=1)
    tr = pair.track
    uw, dr, _, _, i_split = pair.wheel_arrays(du_wheel)
    dz6 = np.full((3, 2) + roll.shape, -1e9)
    for jy in range(2):
        dz6[0, :, :, jy] = side_touch_heights(stock, float(u[0]), du_rail, uw, dr, np.full(60, ys[jy]),
                                              np.ascontiguousarray(roll[:, jy]), -1.0, pair.wheel_offset,
                                              tr.nominal_radius, 0.5 * tr.gauge, i_split)
    surf = np.full((3, 60, u.size), -1.0)
    surf[0] = stock
    kw = dict(du_rail=du_rail, du_wheel=du_wheel, reach=reach, kik_piotrowski=True)
    monkeypatch.setattr(tables, "STOCK_ROLL_STEP", 0.0)
    f_ex, r_ex = tables._strip_sections(pair, ys, roll, dz6, surf, **kw)
    monkeypatch.setattr(tables, "STOCK_ROLL_STEP", 2e-5)
    tables.clear_stock_roll_nodes()
    f_in, r_in = tables._strip_sections(pair, ys, roll, dz6, surf, **kw)
    interpolated, exact, _ = tables.STOCK_ROLL_STATS
    order = np.argsort(roll[:, 0])
    tread0 = f_ex[2, 0, 0, order, 0]
    assert np.max(np.abs(np.diff(tread0)) / tread0[1:]) > 0.1  # the jump is among the rolls
    assert interpolated > 0.5 * roll.size and exact > 0  # most from the nodes; the jump's neighbours solved
    big = f_ex > 1000.0
    assert big[:, 0, 0].sum() > 300  # tread forces of 120 rows at 5 levels
    np.testing.assert_allclose(f_in[big], f_ex[big], rtol=5e-3)
    assert np.array_equal(f_in > 0, f_ex > 0) and np.array_equal(np.isfinite(r_in), np.isfinite(r_ex))
    np.testing.assert_allclose(r_in[8][np.isfinite(r_ex[8])], r_ex[8][np.isfinite(r_ex[8])], rtol=0, atol=1e-7)
    # the same rows with the acceptance test switched off (every interpolation accepted) miss at the jump
    monkeypatch.setattr(tables, "STOCK_ROLL_ACCEPT", {k: np.inf for k in tables.STOCK_ROLL_ACCEPT})
    tables.clear_stock_roll_nodes()
    f_no, _ = tables._strip_sections(pair, ys, roll, dz6, surf, **kw)
    assert np.max(np.abs(f_no[big] / f_ex[big] - 1)) > 0.02
