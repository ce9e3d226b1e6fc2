"""numba's on-disk cache of frogmbs's kernels, invalidated when any kernel source changes.

numba (0.68) keys a cached function by the SHA-256 of *its own* source file and its bytecode: a kernel that calls
a kernel of another module (``flexible_forces_nb`` calls ``wheelrail.contact_forces_nb``, which calls
``creep.creep_force_nb``), or reads a module constant from one (``wheelrail`` freezes ``contact.tables``'s
``CANDIDATES``), embeds that code in its cache entry, and numba does not see when the other file changes: a stale
flexible kernel kept the old contact kernel once (docs/dynamics.md 12.8). Importing this module first in every
kernel module registers cache locators for the files of this package whose source stamp is the digest of all
:data:`KERNEL_SOURCES` (with the file's own hash): any change of one of them invalidates every frogmbs entry at
its next load, and numba recompiles and overwrites it. The cache stays where numba puts it (``__pycache__`` beside
the source, or ``NUMBA_CACHE_DIR``, or the user-wide cache for a read-only install); other packages' numba
functions keep numba's own locators.

Concurrent processes: numba writes every index and data file to a temporary name and renames it
(``os.replace``, atomic on one file system), so a reader never sees a partial file. Two processes compiling the
same function with the same signature write the same entry. (Two processes adding *different* signatures of one
function at the same moment can pair an index entry with the other's data file, a race of numba's numbering;
frogmbs's pool runs its kernels' first compilation in one process per kernel group before any evaluation starts:
:meth:`frogmbs.study.DesignEvaluator.warmups`, docs/optimization.md.)
"""

from __future__ import annotations

import hashlib
import os

from numba.core import caching

__all__ = ["KERNEL_SOURCES", "kernel_sources_digest"]

_PKG = os.path.dirname(os.path.abspath(__file__))

#: The files whose code a compiled kernel of frogmbs can contain: every module that defines a kernel and every
#: frogmbs module those import at module level (``tests/test_numba_cache.py`` checks that the list is complete),
#: relative to the package.
KERNEL_SOURCES = (
    "_numba_cache.py",
    "errors.py",
    "contact/creep.py",
    "contact/hertz.py",
    "contact/normal.py",
    "contact/search.py",
    "contact/tables.py",
    "model/flexkernel.py",
    "model/track.py",
    "model/wheelrail.py",
    "simulation/_butterworth_nb.py",
)

_DIGEST: list[str] = []


def kernel_sources_digest() -> str:
    """SHA-256 over the names and bytes of :data:`KERNEL_SOURCES` (read once per process)."""
    if not _DIGEST:
        h = hashlib.sha256()
        for rel in KERNEL_SOURCES:
            h.update(rel.encode() + b"\0")
            with open(os.path.join(_PKG, rel), "rb") as f:
                h.update(f.read())
            h.update(b"\0")
        _DIGEST.append(h.hexdigest())
    return _DIGEST[0]


def _in_package(py_file) -> bool:
    try:
        return os.path.commonpath([_PKG, os.path.abspath(py_file)]) == _PKG
    except ValueError:  # another drive (Windows)
        return False


class _GroupStamp:
    """The source stamp: numba's (the file's own hash) and the digest of every kernel source."""

    def get_source_stamp(self):
        return super().get_source_stamp(), kernel_sources_digest()

    @classmethod
    def from_function(cls, py_func, py_file):
        if not _in_package(py_file):
            return None
        return super().from_function(py_func, py_file)


def _numba(name):
    # the public names of recent numba (0.68 here); older versions have them with a leading underscore
    found = getattr(caching, name, None) or getattr(caching, "_" + name, None)
    if found is None:
        raise AttributeError(f"numba.core.caching has neither {name} nor _{name}")
    return found


def _make_locators() -> list[type]:
    """The three locator classes (NUMBA_CACHE_DIR, beside the source, user-wide) with the group stamp."""
    return [type(f"_Group{base}", (_GroupStamp, _numba(base)), {})
            for base in ("UserProvidedCacheLocator", "InTreeCacheLocator", "UserWideCacheLocator")]


_REGISTERED: list[type] = []


def _register() -> bool:
    """Put the group-stamped locators in front of numba's own; True when they are in place.

    They reach into numba's internals (``CacheImpl._locator_classes``): on a numba whose internals differ, this
    warns and leaves numba's own per-file cache in place (correct for a kernel whose callees do not change;
    after an edit of a callee, delete the ``__pycache__`` entries or set ``NUMBA_DISABLE_JIT``/a new
    ``NUMBA_CACHE_DIR``) instead of making frogmbs impossible to import.
    """
    if _REGISTERED:
        return True
    try:
        classes = _make_locators()
        locators = _numba("CacheImpl")._locator_classes
        if not isinstance(locators, list):
            raise TypeError(f"CacheImpl._locator_classes is a {type(locators).__name__}, not a list")
    except (AttributeError, TypeError) as exc:
        import warnings

        warnings.warn(f"frogmbs: numba's cache internals are not the expected ones ({exc}); a kernel's cache "
                      "entry is then invalidated only by its own file, not by a change of a kernel it calls",
                      RuntimeWarning, stacklevel=2)
        return False
    # numba's own order (a NUMBA_CACHE_DIR first, then beside the source, then the user-wide cache)
    locators[:0] = classes
    _REGISTERED.extend(classes)
    return True


_register()
