"""A long-running worker's memory stays flat (issue 13, item 1).

Exudyn keeps user functions inside the C++ system, out of sight of Python's garbage collector; a callback that
references the model (which owns the SystemContainer) makes a cycle that is never freed, and every run then keeps
its record array and packed contact tables alive (about 12 MB per crossing before the fix).
"""

import gc
import weakref
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def _rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096 / 1e6


@pytest.fixture(scope="module")
def default_table():
    from frogmbs import api

    sc = api.load_scenario(REPO / "scenarios" / "no12_main_facing.toml")
    return sc, api.contact_table(sc)


def _watch_models(monkeypatch) -> list:
    """Weak references (model, its record, its packed table) of every model that ``build_vehicle_model`` makes
    from now on, appended to the returned list."""
    from frogmbs.model import assemble

    refs = []
    orig = assemble.build_vehicle_model

    def spy(*a, **k):
        m = orig(*a, **k)
        refs.append((weakref.ref(m), weakref.ref(m.rec), weakref.ref(m.kernel.tab)))
        return m

    monkeypatch.setattr(assemble, "build_vehicle_model", spy)
    return refs


def test_model_and_its_arrays_are_freed_after_a_run(default_table, monkeypatch):
    from frogmbs.simulation.simulator import Simulator

    sc, table = default_table
    refs = _watch_models(monkeypatch)
    res = Simulator().run(table, sc.run.speed, duration=0.02, progress=lambda f: None)
    assert res.status == "ok"
    del res
    gc.collect()
    assert refs and all(r() is None for r in refs[0]), "the Exudyn model, its record or its table outlived the run"


@pytest.mark.skipif(not Path("/proc/self/statm").is_file(), reason="needs /proc to read the resident memory")
def test_resident_memory_flat_over_30_simulations(default_table):
    """30 runs in one process (the default scenario's table, 0.04 s each): RSS after the 30th within 50 MB of the
    5th. Before the fix each run kept its 5.2 MB packed table and its record: +130 MB over the 25 runs."""
    from frogmbs.simulation.simulator import Simulator

    sc, table = default_table
    sim = Simulator()
    rss = []
    for i in range(30):
        res = sim.run(table, sc.run.speed, duration=0.04, progress=lambda f: None)
        assert res.status == "ok", res.reason
        del res
        gc.collect()
        rss.append(_rss_mb())
    assert rss[29] - rss[4] < 50.0, f"RSS grew from {rss[4]:.0f} MB (5th run) to {rss[29]:.0f} MB (30th)"


def test_flexible_model_is_freed_after_a_run(default_table, monkeypatch):
    """The flexible track's force function caches the system's accessors for one solve: the solve must drop them,
    or they would tie the model to its C++ system as above."""
    from frogmbs.model.track import FlexibleTrack
    from frogmbs.simulation.simulator import Simulator

    sc, table = default_table
    refs = _watch_models(monkeypatch)
    res = Simulator(track=FlexibleTrack()).run(table, sc.run.speed, duration=0.005)
    assert res.status == "ok", res.reason
    del res
    gc.collect()
    assert refs and all(r() is None for r in refs[0]), "the flexible model or its record outlived the run"
