"""Which code computed a sweep point: a digest of the sources that compute its results.

A point's id says what was computed (its parameters), not how. Every point record carries
the digest of the modules that compute it (everything in the package but the command
line, the report and the results file writer), so that a sweep resumed after squeal's
code has changed can say how many of the points it keeps were computed by other code.
"""

from __future__ import annotations

import hashlib
from functools import lru_cache
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent
NOT_COMPUTING = ("report/", "cli", "sweep/store.py")   # path prefixes, relative to the package


@lru_cache(maxsize=1)
def code_digest() -> str:
    """The first 12 hex digits of the SHA-256 of the package's computing sources (their
    relative paths and contents, in path order)."""
    digest = hashlib.sha256()
    for path in sorted(PACKAGE.rglob("*.py")):
        name = path.relative_to(PACKAGE).as_posix()
        if name.startswith(NOT_COMPUTING):
            continue
        digest.update(name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:12]
