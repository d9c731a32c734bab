"""The editor's view of the scene's :class:`viewer.document.Document`.

Every part of the editor that needs the math of curve ``i`` asks :meth:`CurveCache.curve`;
an edit tells the document what it changed with :meth:`CurveCache.set` (with the keys a
drag moved), which also drops what was derived from the old curve (:meth:`CurveCache.memo`:
the marker's arc-length table, the continuity joints) and records the index for the
window. The window draws from the same document (``Renderer.draw(document=...)``), so a
drag repacks the keys it moved and compares nothing.
"""

from __future__ import annotations

from viewer.document import Document

__all__ = ["CurveCache"]


class CurveCache(Document):
    """The document of the scene an editor edits: every edit goes through :meth:`set`,
    :meth:`append` or :meth:`reset`, so nothing is compared to find what changed.

    Examples
    --------
    >>> from viewer.scene import Scene
    >>> cache = CurveCache(Scene.demo())
    >>> cache.curve(0) is cache.curve(0), sorted(cache.take_changes())[:2]
    (True, [0, 1])
    >>> cache.memo(0, "segments", lambda: cache.curve(0).segments)
    6
    """
