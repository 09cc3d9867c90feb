"""Numba kernels: plain functions over arrays and floats, no units, no objects.

Each kernel has a validating Python wrapper elsewhere in the package and a plain NumPy
twin in ``tests/reference/`` that it is tested against.

Numba's on-disk cache (``cache=True``) checks only the source file of the function it
compiled, not those of the njit functions it calls from other modules: after an edit of
``fastsim.py`` the cached integrators of ``timedomain.py`` would keep the old contact law.
So on import the cache files of this package are dropped whenever any kernel source has
changed since they were written (a digest of every module here, kept beside them).
"""

from __future__ import annotations

import hashlib
from pathlib import Path


def _drop_stale_cache(here: Path | None = None) -> None:
    """Delete the Numba cache files (``__pycache__/*.nbi, *.nbc``) of the package in
    ``here`` (default: this one) when the digest of its sources differs from the one
    stored with them."""
    here = here or Path(__file__).resolve().parent
    digest = hashlib.sha256(b"".join(p.read_bytes() for p in sorted(here.glob("*.py")))).hexdigest()
    cache = here / "__pycache__"
    stamp = cache / "numba-sources.sha256"
    try:
        if stamp.is_file() and stamp.read_text(encoding="ascii").strip() == digest:
            return
        for path in [*cache.glob("*.nbi"), *cache.glob("*.nbc")]:
            path.unlink(missing_ok=True)
        cache.mkdir(exist_ok=True)
        stamp.write_text(digest, encoding="ascii")
    except OSError:             # a read-only installation: Numba then caches elsewhere
        pass


_drop_stale_cache()
