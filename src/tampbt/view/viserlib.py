"""viser and its URDF helper, imported with Ctrl-C deferred
(:func:`tampbt.interrupts.deferred_interrupts`): they import trimesh, which catches
``BaseException`` around its own optional imports, so an interrupt during the import
(about half a second) was swallowed and the view served on. Import them from here."""

from tampbt.interrupts import deferred_interrupts

with deferred_interrupts():
    import viser
    from viser.extras import ViserUrdf

__all__ = ["ViserUrdf", "viser"]
