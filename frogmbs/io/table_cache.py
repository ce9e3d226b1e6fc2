"""On-disk cache of contact tables: ``frogmbs simulate`` re-uses the tables of a geometry it has already built.

A contact table (:func:`frogmbs.contact.tables.build_contact_table`) is a pure function of the scenario's geometry
and contact inputs and of the code that builds it. Its cache key is the SHA-256 of

- the scenario's values of every section except ``[scenario]`` (name, description), ``[run]`` and ``[optimize]``
  (nothing there reaches the table builder; the rest is a superset of what does: ``[track]``, ``[frog]``,
  ``[limits]``, ``[contact]``);
- the bytes of every file those values name (profile files, slice files), so a file edited in place is a miss;
- the bytes of every file of the installed ``frogmbs`` package (any change of the code, numba kernels included,
  is a miss; the package version alone would not see changes in a development checkout);
- the versions of Python, numpy, scipy and numba, the platform, and the ``NUMBA_*`` environment variables (they
  can change how the kernels are compiled).

An entry is one ``<key>.npz`` (numpy's format, read with ``allow_pickle=False``: no code runs on loading) holding
the table's arrays and, as JSON, its scalars, its provenance and the key. It is written atomically (temporary file,
fsync, rename), so a reader never sees a partial entry; an entry that cannot be read, or whose stored key differs,
is rebuilt. The folder keeps the :data:`KEEP` most recently used entries (5-9 MB each).

The folder is ``$FROGMBS_CACHE`` if set (``off`` or an empty value: no cache), else ``$XDG_CACHE_HOME/frogmbs/tables``
(``~/.cache/frogmbs/tables``). The optimiser's evaluations do not use it (every design is another table; they
reuse the rows a design does not change from memory instead, :func:`frogmbs.contact.tables.build_contact_table`).
"""

from __future__ import annotations

import dataclasses
import hashlib
import io
import json
import os
import platform
import sys
import zipfile
from pathlib import Path

import numpy as np

__all__ = ["KEEP", "default_cache_dir", "table_key", "load_table", "store_table", "cached_contact_table"]

#: Entries kept in the cache folder (the least recently used beyond this are removed when one is added). [-]
KEEP = 8

_PACKAGE_DIGEST: list[str] = []


def default_cache_dir() -> Path | None:
    """The cache folder (module notes), or None when caching is off."""
    env = os.environ.get("FROGMBS_CACHE")
    if env is not None:
        return None if env.strip().lower() in ("", "off", "0", "no", "false") else Path(env)
    base = os.environ.get("XDG_CACHE_HOME")
    if not base:
        try:
            base = str(Path.home() / ".cache")
        except RuntimeError:  # no home folder to be found: no cache
            return None
    return Path(base) / "frogmbs" / "tables"


def _package_digest() -> str:
    """SHA-256 over the relative path and bytes of every file of the frogmbs package (``__pycache__`` excluded)."""
    if not _PACKAGE_DIGEST:
        root = Path(__file__).resolve().parents[1]
        h = hashlib.sha256()
        for p in sorted(root.rglob("*")):
            rel = p.relative_to(root)
            if p.is_file() and "__pycache__" not in rel.parts and not any(s.startswith(".") for s in rel.parts):
                h.update(str(rel).encode())
                h.update(b"\0")
                h.update(p.read_bytes())
                h.update(b"\0")
        _PACKAGE_DIGEST.append(h.hexdigest())
    return _PACKAGE_DIGEST[0]


def _named_files(values, base: Path | None):
    """Existing files named by the string values (nested), resolved against ``base`` when relative."""
    if isinstance(values, dict):
        for v in values.values():
            yield from _named_files(v, base)
    elif isinstance(values, (list, tuple)):
        for v in values:
            yield from _named_files(v, base)
    elif isinstance(values, str) and values:
        p = Path(values)
        if not p.is_absolute() and base is not None:
            p = base / p
        try:
            if p.is_file():
                yield p
        except OSError:  # a name too long for a path, etc.: not a file
            return


def table_key(scenario) -> str:
    """The cache key of the scenario's contact table (module notes): a hex SHA-256."""
    import numba
    import scipy

    from .results_io import to_jsonable

    inputs = {k: v for k, v in scenario.to_dict().items() if k not in ("scenario", "run", "optimize")}
    base = Path(scenario.source).parent if getattr(scenario, "source", None) is not None else None
    h = hashlib.sha256()
    h.update(json.dumps(to_jsonable(inputs), sort_keys=True).encode())
    files = sorted({str(p.resolve()) for p in _named_files(inputs, base)})
    if getattr(scenario, "slices", None) is not None and Path(scenario.slices).is_file():
        files = sorted(set(files) | {str(Path(scenario.slices).resolve())})
    for f in files:
        h.update(f.encode() + b"\0" + hashlib.sha256(Path(f).read_bytes()).digest())
    env = sorted((k, v) for k, v in os.environ.items() if k.startswith("NUMBA_") and k != "NUMBA_CACHE_DIR")
    h.update(json.dumps([sys.version, np.__version__, scipy.__version__, numba.__version__, platform.platform(),
                         platform.machine(), env]).encode())
    h.update(_package_digest().encode())
    return h.hexdigest()


def _path(cache_dir, key: str) -> Path:
    return Path(cache_dir) / f"{key}.npz"


def load_table(cache_dir, key: str):
    """The cached table of ``key``, or None (no entry, or one that cannot be read or is of another key)."""
    from ..contact.tables import ContactTable

    p = _path(cache_dir, key)
    try:
        with np.load(p, allow_pickle=False) as data:
            doc = json.loads(str(data["__doc__"]))
            if doc.get("key") != key:
                return None
            kw = {name: np.array(data[name]) for name in doc["arrays"]}
    except (OSError, ValueError, KeyError, TypeError, EOFError, zipfile.BadZipFile):  # a damaged entry: rebuilt
        return None
    kw.update(doc["scalars"])
    kw["meta"] = doc["meta"]
    try:
        table = ContactTable(**kw)
    except TypeError:  # fields of another code version (cannot happen with the package digest in the key)
        return None
    try:
        os.utime(p)  # most recently used
    except OSError:
        pass
    return table


def store_table(cache_dir, key: str, table) -> Path | None:
    """Write ``table`` as the entry of ``key`` atomically and keep the :data:`KEEP` newest entries; None (nothing
    written) if the folder cannot be written (the command goes on without the cache)."""
    from ..errors import OutputError
    from .results_io import atomic_write_bytes, to_jsonable

    arrays, scalars = {}, {}
    for f in dataclasses.fields(table):
        v = getattr(table, f.name)
        if f.name == "meta" or v is None:
            continue
        if isinstance(v, np.ndarray):
            arrays[f.name] = v
        else:
            scalars[f.name] = float(v)
    doc = {"key": key, "arrays": sorted(arrays), "scalars": scalars, "meta": to_jsonable(table.meta)}
    buf = io.BytesIO()
    np.savez(buf, __doc__=np.array(json.dumps(doc)), **arrays)
    try:
        Path(cache_dir).mkdir(parents=True, exist_ok=True)
        out = atomic_write_bytes(_path(cache_dir, key), buf.getvalue())
    except (OSError, OutputError):
        return None
    try:
        entries = sorted(Path(cache_dir).glob("*.npz"), key=lambda q: q.stat().st_mtime, reverse=True)
        for old in entries[KEEP:]:
            old.unlink()
    except OSError:  # another process removed one meanwhile
        pass
    return out


def cached_contact_table(scenario, cache_dir, build):
    """The scenario's contact table from ``cache_dir``, or ``build(scenario)`` stored there. Returns
    ``(table, hit)``."""
    import logging

    log = logging.getLogger("frogmbs")
    key = table_key(scenario)
    table = load_table(cache_dir, key)
    if table is not None:
        log.info("contact tables read from the cache %s", _path(cache_dir, key))
        return table, True
    table = build(scenario)
    stored = store_table(cache_dir, key, table)
    log.info("contact tables built%s", f" and cached in {stored}" if stored else " (cache folder not writable)")
    return table, False
