"""Access to pybullet without its chatter: one DIRECT client per owner, quiet loading.

pybullet prints a build banner on import and warnings while parsing URDFs straight to
the C file descriptors; the CLI promises clean stdout (``--json``) and one-line errors on
stderr, so both descriptors are silenced around those calls.
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator
from types import ModuleType

_pybullet: ModuleType | None = None


@contextlib.contextmanager
def quiet_fds() -> Iterator[None]:
    """Redirect the process's stdout and stderr file descriptors to /dev/null."""
    sys.stdout.flush()
    sys.stderr.flush()
    try:
        saved = (os.dup(1), os.dup(2))
    except OSError:  # no real descriptors (embedded interpreter): nothing to silence
        yield
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)


def pybullet() -> ModuleType:
    """The pybullet module, imported without its banner."""
    global _pybullet
    if _pybullet is None:
        if "pybullet" in sys.modules:
            import pybullet as module
        else:
            with quiet_fds():
                import pybullet as module
        _pybullet = module
    return _pybullet


def connect() -> int:
    """A new DIRECT-mode physics client id (not a shared GUI, not global state)."""
    p = pybullet()
    with quiet_fds():
        return int(p.connect(p.DIRECT))
