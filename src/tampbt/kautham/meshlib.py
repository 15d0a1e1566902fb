"""trimesh, imported with Ctrl-C deferred (:func:`tampbt.interrupts.deferred_interrupts`):
its package catches ``BaseException`` around its optional imports, so an interrupt that
came during the import (a few tenths of a second) would be swallowed and the command go
on. Import it from here: ``from tampbt.kautham.meshlib import trimesh``."""

from tampbt.interrupts import deferred_interrupts

with deferred_interrupts():
    import trimesh

__all__ = ["trimesh"]
