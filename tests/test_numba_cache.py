"""numba's on-disk cache of frogmbs's kernels (frogmbs._numba_cache): every kernel source is in the stamp, and a
change of any of them (not only the kernel's own file) makes the cached entry stale."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
from numba.core import caching

from frogmbs import _numba_cache as nc

PKG = Path(nc.__file__).parent


def _module_of(rel: Path) -> str:
    return "frogmbs." + ".".join(rel.with_suffix("").parts)


def test_kernel_sources_cover_every_kernel_module_and_its_frogmbs_imports():
    listed = set(nc.KERNEL_SOURCES)
    by_module = {_module_of(p.relative_to(PKG)): p.relative_to(PKG).as_posix() for p in PKG.rglob("*.py")}
    kernels = [p for p in PKG.rglob("*.py") if "@njit" in p.read_text()]
    assert len(kernels) >= 7
    for p in kernels:
        rel = p.relative_to(PKG)
        assert rel.as_posix() in listed, rel
        pkg = _module_of(rel).rsplit(".", 1)[0]
        for node in ast.parse(p.read_text()).body:  # module-level imports only: what the kernels can see
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    base = pkg.rsplit(".", node.level - 1)[0] if node.level > 1 else pkg
                    mod = base + ("." + node.module if node.module else "")
                else:
                    mod = node.module or ""
                names = [mod] if node.module else [f"{mod}.{a.name}" for a in node.names]
                for m in names:
                    if m in by_module:
                        assert by_module[m] in listed, (rel, m)


def _hermite_cache_hit(monkeypatch, digest=None):
    from frogmbs.model.track import _hermite

    _hermite(0.3, 0.5, 0.1)  # compiled or loaded: the index is on disk now
    if digest is not None:
        monkeypatch.setattr(nc, "_DIGEST", [digest])
    cache = caching.FunctionCache(_hermite.py_func)  # a fresh cache object: the stamp as a new process sees it
    assert isinstance(cache._impl.locator, tuple(nc._REGISTERED))
    sig = _hermite.signatures[0]
    return cache.load_overload(sig, _hermite.targetctx) is not None


def test_a_change_of_another_kernel_source_makes_the_entry_stale(monkeypatch):
    assert _hermite_cache_hit(monkeypatch)
    assert not _hermite_cache_hit(monkeypatch, digest="0" * 64)  # e.g. wheelrail.py edited, track.py not


def test_functions_outside_the_package_keep_numbas_locators(tmp_path):
    f = tmp_path / "other.py"
    f.write_text("def g(x):\n    return x\n")
    ns: dict = {}
    exec(compile(f.read_text(), str(f), "exec"), ns)
    in_tree = next(c for c in nc._REGISTERED if issubclass(c, caching.InTreeCacheLocator))
    assert in_tree.from_function(ns["g"], str(f)) is None
    assert caching.InTreeCacheLocator.from_function(ns["g"], str(f)) is not None


def test_registration_on_an_unexpected_numba_warns_instead_of_breaking_the_import(monkeypatch):
    import types

    assert len(nc._REGISTERED) == 3 and nc._register()  # this numba: in place, and registering twice is a no-op
    assert sum(c in nc._REGISTERED for c in nc._numba("CacheImpl")._locator_classes) == 3
    monkeypatch.setattr(nc, "_REGISTERED", [])
    monkeypatch.setattr(nc, "caching", types.SimpleNamespace())  # a numba without these internals
    with pytest.warns(RuntimeWarning, match="cache internals"):
        assert nc._register() is False
    assert nc._REGISTERED == []


_CALL = """
import sys
from frogmbs.model.track import _hermite
v = _hermite(0.3, 0.5, 0.1)
print(repr(v), len(_hermite.stats.cache_hits), len(_hermite.stats.cache_misses))
"""


def test_two_processes_writing_one_cache_at_once_leave_an_entry_that_loads(tmp_path):
    """Two processes compile the same kernel into an empty cache at the same moment (numba writes every file under
    a temporary name and renames it): a third process then loads it (a cache hit, no compilation) and computes the
    same value."""
    import os
    import subprocess
    import sys

    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    env["PYTHONPATH"] = str(PKG.parent) + os.pathsep + env.get("PYTHONPATH", "")
    procs = [subprocess.Popen([sys.executable, "-c", _CALL], env=env, stdout=subprocess.PIPE, text=True)
             for _ in range(2)]
    outs = [p.communicate(timeout=300)[0] for p in procs]
    assert all(p.returncode == 0 for p in procs)
    third = subprocess.run([sys.executable, "-c", _CALL], env=env, capture_output=True, text=True, timeout=300,
                           check=True).stdout
    value, hits, misses = third.rsplit(maxsplit=2)
    assert (int(hits), int(misses)) == (1, 0)  # loaded, not compiled
    assert all(o.rsplit(maxsplit=2)[0] == value for o in outs)
    assert not [f for f in os.listdir(next(tmp_path.iterdir())) if ".tmp." in f]  # no temporary file left
