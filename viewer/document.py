"""The document: a scene plus what is built from each of its objects, with a revision each.

Every backend and the editor read a scene through a :class:`Document` instead of building
from the plain data themselves:

- each object of the scene (a curve today; surfaces plug in the same way) has an
  :class:`SceneObject` holding its spec, its built form (``splines`` curve, made on first
  use and kept until the spec changes) and a :attr:`SceneObject.revision` that moves on
  every change;
- :meth:`Document.update` finds what a user changed in the plain data since the last
  call — specs added, removed, replaced or reordered, fields set, keys moved in place
  (``scene.curves[0].points[3] = ...``) — with a handful of vectorized comparisons, and
  says which keys moved, so that a GPU batch repacks those keys and compares nothing;
- an editor that knows what it changed says so (:meth:`Document.set`, with the keys a
  drag moved), and nothing is compared at all;
- :meth:`Document.save` and :meth:`Document.dumps` run the scene's checks without
  building again the curves built here (a curve that built is a valid curve; the
  loader's builds are kept), and join each curve's file text, kept per revision: saving
  and autosave build nothing and write out only the curves changed.

Change detection is exact, not a heuristic: a spec's fields are compared by identity
against the values seen last (the document holds those values, so no identity can be
reused), and every array the user can write into is compared element by element against
a copy (all curves' keys in one comparison).

No OpenGL here: the document is what the GL batch, the SVG exporter and the editor share.

Example
-------
>>> from viewer.scene import CurveSpec, Scene
>>> scene = Scene(curves=[CurveSpec("catmull-rom", [[0, 0], [1, 1], [2, 0], [3, 1]])])
>>> document = Document(scene)
>>> document.curve(0).segments
3
>>> scene.curves[0].points[2] = (2.0, 0.5)       # the user edits the plain data
>>> document.update()
{0: (2,)}
>>> document.update()                             # nothing changed since
{}
"""

from __future__ import annotations

import itertools
import operator
import os
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import numpy as np

__all__ = ["Document", "SceneObject", "CurveObject", "SurfaceObject", "OBJECT_KINDS",
           "Changes"]

#: Per changed object index: the keys that moved (a sorted tuple) or None for "anything
#: may have changed" (rebuild it whole).
Changes = dict[int, "tuple[int, ...] | None"]

_REVISIONS = itertools.count(1)


class SceneObject:
    """One object of a scene (an entry of one of its lists) and what is built from it.

    A kind of object is a subclass that names the scene list it lives in
    (:attr:`collection`) and says how to build it (:meth:`build_spec`); the document
    tracks changes the same way for every kind.

    Attributes
    ----------
    spec : object
        The plain-data entry of the scene (a :class:`viewer.scene.CurveSpec`).
    revision : int
        Moves (to a number never used before, by any object) whenever the spec changes.
    moved : (int, tuple of int) or None
        ``(revision before, keys)`` when the last change only moved those keys; None
        when anything may have changed.
    """

    #: The scene attribute holding the list of such objects.
    collection = ""
    #: A field holding an (n, dim) float array the user may write into in place, compared
    #: for all objects of the list at once (None: every array field on its own).
    bulk_field: str | None = None

    __slots__ = ("spec", "revision", "moved", "_built", "_fields", "_arrays", "derived",
                 "validated", "scene")

    def __init__(self, spec: Any, built: Any = None, scene: Any = None) -> None:
        self.spec = spec
        #: The scene the object is in (what a surface built from curves reads).
        self.scene = scene
        self.revision = next(_REVISIONS)
        self.moved: tuple[int, tuple[int, ...]] | None = None
        self._built = built
        self.derived: dict[str, Any] = {}
        #: The revision last found valid for a file (None: not checked yet).
        self.validated: int | None = None
        self._remember()

    def _remember(self) -> None:
        """Take note of the spec's field values (kept, so identities stay theirs) and copy
        the arrays other than the bulk one (the user may write into them).

        NB: into the same dict each time: the collection compares all objects' dicts with
        their specs' in one pass over a list it keeps of them."""
        if hasattr(self, "_fields"):
            self._fields.clear()
            self._fields.update(vars(self.spec))
        else:
            self._fields = dict(vars(self.spec))
        fields = self._fields
        # NB: the arrays counted in C first: most specs hold none but their keys.
        arrays = sum(map(isinstance, fields.values(), itertools.repeat(np.ndarray)))
        if arrays > isinstance(fields.get(self.bulk_field), np.ndarray):
            self._arrays = {name: value.copy() for name, value in fields.items()
                            if isinstance(value, np.ndarray) and name != self.bulk_field}
        else:
            self._arrays = {}

    def changed(self, moved: Sequence[int] | None = None, built: Any = None) -> None:
        """The spec changed (only keys ``moved``, when given): drop what was built."""
        before = self.revision
        self.revision = next(_REVISIONS)
        self.moved = None if moved is None else (before, tuple(sorted(int(k) for k in moved)))
        self._built = built
        self.derived.clear()
        self._remember()

    def fields_changed(self) -> bool:
        """True if a field of the spec was set since :meth:`_remember` or an array other
        than the bulk one was written into."""
        current = vars(self.spec)
        try:
            same = self._fields == current
        except Exception:  # noqa: BLE001 -- an array replaced: compared by value below
            same = _same_fields(self._fields, current)
        if not same:
            return True
        return any(not np.array_equal(copy, current[name], equal_nan=True)
                   for name, copy in self._arrays.items())

    @property
    def built(self) -> Any:
        """The built form (made now if it was not yet)."""
        if self._built is None:
            self._built = self.build_spec(self.spec, self.scene)
        return self._built

    @property
    def is_built(self) -> bool:
        return self._built is not None

    @staticmethod
    def build_spec(spec: Any, scene: Any) -> Any:
        """The built form of ``spec`` (an entry of ``scene``'s list)."""
        raise NotImplementedError

    def memo(self, name: str, build: Callable[[], Any]) -> Any:
        """``build()``, computed once per revision and kept under ``name``."""
        if name not in self.derived:
            self.derived[name] = build()
        return self.derived[name]


class CurveObject(SceneObject):
    """A curve of ``scene.curves``: its built form is ``spec.to_curve()``.

    Examples
    --------
    >>> from viewer.scene import CurveSpec
    >>> CurveObject(CurveSpec("bezier", [[0, 0], [1, 2], [3, 2], [4, 0]])).built.segments
    1
    """

    collection = "curves"
    bulk_field = "points"
    __slots__ = ()

    @staticmethod
    def build_spec(spec: Any, scene: Any) -> Any:
        # NB: coordinates near float64's limit overflow inside the spline math; that is
        # reported by the layers with the scene path (check_representable), not here.
        with np.errstate(over="ignore", invalid="ignore"):
            return spec.to_curve()


class SurfaceObject(SceneObject):
    """A surface of ``scene.surfaces``: its built form is ``spec.to_surfaces(scene)`` (a
    list of ``splines.Surface``). Tracked for changes like a curve (its arrays compared
    one by one); a surface built from curves also changes whenever they do, which moves
    the document's revision too."""

    collection = "surfaces"
    __slots__ = ()

    @staticmethod
    def build_spec(spec: Any, scene: Any) -> Any:
        return spec.to_surfaces(scene)


#: The kinds of object a document tracks, one per scene list. A new kind is a
#: SceneObject subclass added here; the document tracks, builds and revises it as it does
#: curves.
OBJECT_KINDS: list[type[SceneObject]] = [CurveObject, SurfaceObject]


def _same_fields(old: dict[str, Any], new: dict[str, Any]) -> bool:
    """``old == new`` where values may be arrays (compared by value)."""
    if old.keys() != new.keys():
        return False
    for name, value in old.items():
        other = new[name]
        if value is other:
            continue
        if isinstance(value, np.ndarray) or isinstance(other, np.ndarray):
            try:
                if not (np.shape(value) == np.shape(other)
                        and np.array_equal(value, other, equal_nan=True)):
                    return False
            except Exception:  # noqa: BLE001 -- not comparable: changed
                return False
            continue
        try:
            if not bool(value == other):
                return False
        except Exception:  # noqa: BLE001
            return False
    return True


class _Collection:
    """The objects of one scene list, in the list's order, and a copy of their bulk
    arrays (all of them end to end) that in-place writes are found against."""

    def __init__(self, kind: type[SceneObject]) -> None:
        self.kind = kind
        self.scene: Any = None
        self.objects: list[SceneObject] = []
        self._bulk: np.ndarray | None = None          # the bulk arrays seen last, raveled
        self._offsets = np.zeros(1, dtype=np.int64)    # (objects + 1,) starts in _bulk
        self._widths = np.zeros(0, dtype=np.int64)     # (objects,) numbers per key
        # After the list changed: position -> the bulk array its object had last.
        self._old: dict[int, np.ndarray] = {}
        # Whether an object has arrays beside the bulk one (compared one by one).
        self._has_arrays = True
        # The objects' specs and field dicts, in order (what one pass compares).
        self._specs: list[Any] = []
        self._field_dicts: list[dict[str, Any]] = []

    def _lists(self) -> tuple[list[Any], list[dict[str, Any]]]:
        """The objects' specs and remembered fields, as lists (made again when the list of
        objects changed: an object keeps its spec and its fields dict for life)."""
        objects = self.objects
        if len(self._specs) != len(objects) or (objects and self._specs[-1] is not
                                                objects[-1].spec):
            self._specs = [o.spec for o in objects]
            self._field_dicts = [o._fields for o in objects]
        return self._specs, self._field_dicts

    def specs(self, scene: Any) -> list[Any]:
        self.scene = scene
        return getattr(scene, self.kind.collection, ())

    def adopt(self, specs: Sequence[Any], take_built: bool) -> list[int] | None:
        """Match the objects to ``specs`` by identity. Returns the positions now holding
        another object than before (new specs, or moved ones), None if the list is as it
        was."""
        objects = self.objects
        if len(objects) == len(specs) and all(map(operator.is_, self._lists()[0], specs)):
            return None
        # NB: the objects hold their specs, so an id here stays that spec's.
        known = {id(o.spec): (position, o) for position, o in enumerate(objects)}
        adopted, fresh, old = [], [], {}
        for position, spec in enumerate(specs):
            before, found = known.pop(id(spec), (None, None))
            if found is None or found.spec is not spec:
                found = self.kind(spec, _take_built(spec) if take_built and
                                  self.kind is CurveObject else None, self.scene)
            elif self._bulk is not None:
                old[position] = self._bulk[self._offsets[before]:self._offsets[before + 1]]
            if before != position:
                fresh.append(position)
            adopted.append(found)
        self.objects, self._old = adopted, old
        self._specs, self._field_dicts = [], []
        self._has_arrays = any(o._arrays for o in adopted)
        return fresh

    def _ravel(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """All bulk arrays end to end (float64), their starts and widths."""
        name = self.kind.bulk_field
        arrays = list(map(operator.attrgetter(name), self._lists()[0]))
        try:
            shapes = np.array(list(map(operator.attrgetter("shape"), arrays)), dtype=np.int64)
            if shapes.shape != (len(arrays), 2):
                raise ValueError("not all (n, dim) arrays")
            widths, sizes = shapes[:, 1], shapes[:, 0] * shapes[:, 1]
            if len(arrays) and (widths == widths[0]).all():
                flat = np.concatenate(arrays, axis=0, dtype=np.float64).reshape(-1)
            else:
                flat = np.concatenate([a.reshape(-1) for a in arrays] or [np.zeros(0)],
                                      dtype=np.float64)
        except (AttributeError, IndexError, ValueError, TypeError):
            # Not arrays of keys (a list the user assigned, a malformed value): each as
            # float64 as far as it converts; such a spec is rebuilt (and refused there,
            # with its place) anyway.
            converted = [np.atleast_2d(np.asarray(a, dtype=np.float64)) for a in arrays]
            widths = np.array([c.shape[1] if c.ndim == 2 else 0 for c in converted],
                              dtype=np.int64)
            sizes = np.array([c.size for c in converted], dtype=np.int64)
            flat = np.concatenate([c.reshape(-1) for c in converted] or [np.zeros(0)])
        offsets = np.zeros(len(arrays) + 1, dtype=np.int64)
        np.cumsum(sizes, out=offsets[1:])
        return flat, offsets, widths

    def find_changes(self, fresh: Sequence[int] = ()) -> Changes:
        """Objects whose spec changed since the last call (``fresh`` positions: new there,
        reported whole), and the keys that moved."""
        changes: Changes = dict.fromkeys(fresh)
        objects = self.objects
        specs, fields = self._lists()
        try:
            # NB: one dict comparison per object, values compared by identity first (the
            # objects hold the values seen, so an identity is never another value's); in
            # one C pass over the lists.
            differ = np.flatnonzero(np.fromiter(
                map(operator.ne, fields, map(vars, specs)), bool, len(specs))).tolist()
        except Exception:  # noqa: BLE001 -- an array field replaced: compared by value
            differ = [index for index, o in enumerate(objects)
                      if not _same_fields(o._fields, vars(o.spec))]
        with_arrays = [index for index, o in enumerate(objects) if o._arrays] \
            if self._has_arrays else []
        for index in differ + [i for i in with_arrays if objects[i].fields_changed()]:
            if index not in changes:
                changes[index] = None
        if self.kind.bulk_field is not None:
            self._bulk_changes(changes)
        for index, moved in changes.items():
            if index not in fresh:
                objects[index].changed(moved)
        self._has_arrays = any(o._arrays for o in objects) if changes or fresh \
            else self._has_arrays
        return changes

    def _bulk_changes(self, changes: Changes) -> None:
        """Add the objects whose bulk arrays were written into to ``changes``."""
        flat, offsets, widths = self._ravel()
        old = self._bulk
        if old is not None and not self._old and len(old) == len(flat) \
                and np.array_equal(offsets, self._offsets) \
                and np.array_equal(widths, self._widths):
            # One comparison of every key. NB: NaN != NaN: a NaN key stays NaN.
            differ = (old != flat) & ~(np.isnan(old) & np.isnan(flat))
            places = np.flatnonzero(differ)
            if places.size:
                owners = np.searchsorted(offsets, places, side="right") - 1
                for owner in np.unique(owners).tolist():
                    if owner in changes:
                        continue
                    mine = places[owners == owner] - offsets[owner]
                    keys = np.unique(mine // max(int(widths[owner]), 1))
                    changes[owner] = tuple(keys.tolist())
        else:
            # The list or a spec's keys were replaced: each kept object on its own,
            # against the keys it had (where it was, when the list is as it was).
            same_list = not self._old and len(self._offsets) == len(offsets)
            for index in range(len(self.objects)):
                if index in changes:
                    continue
                if old is None:
                    before = None
                elif same_list:
                    before = old[self._offsets[index]:self._offsets[index + 1]]
                else:
                    before = self._old.get(index)
                now = flat[offsets[index]:offsets[index + 1]]
                if before is None or before.shape != now.shape:
                    changes[index] = None
                    continue
                places = np.flatnonzero((before != now) & ~(np.isnan(before) & np.isnan(now)))
                if places.size:
                    changes[index] = tuple(np.unique(places // max(int(widths[index]), 1))
                                           .tolist())
        self._bulk, self._offsets, self._widths, self._old = flat, offsets, widths, {}

    def snapshot_bulk(self) -> None:
        """Take the bulk arrays as they are now as the ones seen last."""
        if self.kind.bulk_field is not None:
            self._bulk, self._offsets, self._widths = self._ravel()
        self._old = {}

    def refresh_bulk(self, index: int) -> None:
        """Object ``index`` was edited by the document's owner: its bulk array as it is
        now is the one seen (a drag writes keys in place)."""
        if self._bulk is None or self.kind.bulk_field is None or self._old:
            self.snapshot_bulk()
            return
        array = getattr(self.objects[index].spec, self.kind.bulk_field)
        start, stop = self._offsets[index], self._offsets[index + 1]
        if not isinstance(array, np.ndarray) or array.size != stop - start or \
                array.ndim != 2 or array.shape[1] != self._widths[index]:
            self.snapshot_bulk()    # the layout moved
            return
        self._bulk[start:stop] = array.reshape(-1)


def _take_built(spec: Any) -> Any:
    """The curve the loader built while validating ``spec``, if the spec is unchanged
    since (:func:`viewer.scene.model.kept_build`); None otherwise."""
    from viewer.scene.model import kept_build

    return kept_build(spec)


class Document:
    """A scene and each object's built form, revision and validity, kept by change.

    Parameters
    ----------
    scene : viewer.scene.Scene
        Plain data, edited by its owner (the user, a script, the editor). The document
        holds it, never copies it.

    Attributes
    ----------
    scene : viewer.scene.Scene
    revision : int
        Moves whenever any object changes (what caches of the whole picture compare).
    layout : int
        Moves whenever objects are added, removed, replaced or reordered.

    Examples
    --------
    >>> from viewer.scene import CurveSpec, Scene
    >>> scene = Scene(curves=[CurveSpec("natural", [[0, 0], [1, 1], [2, 0]])])
    >>> document = Document(scene)
    >>> scene.curves.append(CurveSpec("bezier", [[0, 0], [1, 2], [3, 2], [4, 0]]))
    >>> document.update(), len(document.curves())
    ({1: None}, 2)
    >>> scene.curves[0].color = "#ff0000"
    >>> document.update()
    {0: None}
    """

    def __init__(self, scene: Any) -> None:
        from viewer.scene.model import paused_collection

        self.scene = scene
        self._collections = {kind.collection: _Collection(kind) for kind in OBJECT_KINDS}
        self.revision = next(_REVISIONS)
        self.layout = self.revision
        #: Indices of curves changed since :meth:`take_changes` (an editor's window).
        self._pending: set[int] = set()
        with paused_collection():
            for collection in self._collections.values():
                collection.adopt(collection.specs(scene), take_built=True)
                collection.snapshot_bulk()
        self._keep_loaded_builds()
        self._pending = set(range(len(self._curves.objects)))
        self._layer_cache: Any = None
        self._reading: tuple[int, list[Any], np.ndarray] | None = None

    def _keep_loaded_builds(self) -> None:
        """The curves the loader built to validate the specs stand for their specs (and
        the specs count as checked) where no key was written since: all compared at once."""
        objects = [o for o in self._curves.objects if o.is_built]
        if not objects:
            return
        built = [np.asarray(o._built.points, dtype=np.float64) for o in objects]
        given = [np.asarray(o.spec.points, dtype=np.float64) for o in objects]
        if [b.shape for b in built] == [g.shape for g in given]:
            same = np.concatenate([b.reshape(-1) == g.reshape(-1)
                                   for b, g in zip(built, given, strict=True)]
                                  if len(objects) < 64 else
                                  [np.concatenate([b.reshape(-1) for b in built])
                                   == np.concatenate([g.reshape(-1) for g in given])])
            if same.all():
                for obj in objects:
                    obj.validated = obj.revision
                return
        for obj, b, g in zip(objects, built, given, strict=True):
            if b.shape == g.shape and np.array_equal(b, g):
                obj.validated = obj.revision
            else:
                obj._built = None

    @property
    def layer_cache(self) -> Any:
        """The :class:`viewer.layers.LayerCache` of this document's pictures: each curve's
        layer pieces, kept against its revision."""
        if self._layer_cache is None:
            from viewer.layers import LayerCache

            self._layer_cache = LayerCache()
        return self._layer_cache

    @property
    def _curves(self) -> _Collection:
        return self._collections["curves"]

    # ------------------------------------------------------------------ reading

    @property
    def objects(self) -> list[SceneObject]:
        """The curve objects, in scene order."""
        return self._curves.objects

    def curve(self, index: int) -> Any:
        """The ``splines`` curve of ``scene.curves[index]`` (built once per change)."""
        return self._curves.objects[index].built

    def curves(self) -> list[Any]:
        """Every curve's ``splines`` curve, in scene order."""
        return list(self._read()[1])

    def revisions(self) -> np.ndarray:
        """(curves,) int64: each curve object's revision."""
        return self._read()[2].copy()

    def _read(self) -> tuple[int, list[Any], np.ndarray]:
        """(document revision, curves, revisions), made again when the document's revision
        moved (every change of an object moves it): a frame that changed nothing reads
        them without a pass over the objects."""
        if self._reading is None or self._reading[0] != self.revision:
            objects = self._curves.objects
            self._reading = (self.revision, [obj.built for obj in objects],
                             np.fromiter((o.revision for o in objects), np.int64,
                                         len(objects)))
        return self._reading

    def changes_since(self, revisions: np.ndarray) -> Changes:
        """The curves whose revision is not the one in ``revisions`` (from
        :meth:`revisions`, same layout), with the keys moved since where that is known."""
        now = self.revisions()
        changes: Changes = {}
        for index in np.flatnonzero(now != revisions).tolist():
            moved = self._curves.objects[index].moved
            changes[index] = moved[1] if moved is not None and moved[0] == revisions[index] \
                else None
        return changes

    # ------------------------------------------------------------------ changes

    def update(self) -> Changes:
        """Find what changed in the scene's plain data since the last call.

        An owner that makes every edit through :meth:`set`, :meth:`append` and
        :meth:`reset` (the editor) need not call it; one that also lets others write
        into the scene calls it before its own edits.

        Returns
        -------
        dict
            Curve index → the keys moved (a sorted tuple) or None (rebuilt whole);
            specs added, replaced or moved are in it with None.
        """
        changes: Changes = {}
        moved = False
        for collection in self._collections.values():
            count = len(collection.objects)
            fresh = collection.adopt(collection.specs(self.scene), take_built=False)
            if fresh is not None and len(collection.objects) != count:
                self.layout = next(_REVISIONS)
                moved = True
            found = collection.find_changes(fresh or ())
            moved = moved or bool(found)
            if collection.kind is CurveObject:
                changes = found
        if moved:
            self.revision = next(_REVISIONS)
            self._pending.update(changes)
        return changes

    def set(self, index: int, curve: Any = None, *, keys: Iterable[int] | None = None
            ) -> None:
        """The owner changed ``scene.curves[index]`` (replaced it, or wrote into it):
        ``curve`` is its new built form when the owner has it, ``keys`` the keys it moved
        when that is all it did. Nothing is compared.

        Examples
        --------
        >>> from viewer.scene import CurveSpec, Scene
        >>> scene = Scene(curves=[CurveSpec("catmull-rom", [[0, 0], [1, 1], [2, 0]])])
        >>> document = Document(scene)
        >>> scene.curves[0].points[1] = (1, 2)
        >>> document.set(0, keys=[1]); document.objects[0].moved[1]
        (1,)
        """
        collection = self._curves
        count = len(collection.objects)
        if collection.adopt(collection.specs(self.scene), take_built=False) is not None:
            if len(collection.objects) != count:
                self.layout = next(_REVISIONS)
            collection.snapshot_bulk()
        obj = collection.objects[index]
        obj.changed(None if keys is None else list(keys), built=curve)
        collection._has_arrays = collection._has_arrays or bool(obj._arrays)
        collection.refresh_bulk(index)
        self.revision = next(_REVISIONS)
        self._pending.add(index)

    def append(self, curve: Any = None) -> None:
        """The owner appended a curve to ``scene.curves``; ``curve`` is its built form."""
        collection = self._curves
        spec = collection.specs(self.scene)[-1]
        collection.objects.append(CurveObject(spec, curve, self.scene))
        collection._has_arrays = collection._has_arrays or bool(collection.objects[-1]._arrays)
        collection.snapshot_bulk()
        self.revision = self.layout = next(_REVISIONS)
        self._pending.add(len(collection.objects) - 1)

    def reset(self) -> None:
        """Anything may have changed (the owner replaced the scene's lists, undo): adopt
        them again; objects whose specs are the same objects, unchanged, stay built."""
        for collection in self._collections.values():
            count = len(collection.objects)
            fresh = collection.adopt(collection.specs(self.scene), take_built=False)
            if fresh is not None and len(collection.objects) != count:
                self.layout = next(_REVISIONS)
            found = collection.find_changes(fresh or ())
            if collection.kind is CurveObject:
                self._pending.update(found)
        self.revision = next(_REVISIONS)

    def take_changes(self) -> set[int]:
        """Curve indices changed since the last call (what an editor's window redraws)."""
        changed, self._pending = self._pending, set()
        return changed

    # ------------------------------------------------------------------ the editor's cache

    def memo(self, index: int, name: str, build: Callable[[], Any]) -> Any:
        """``build()``, once per revision of curve ``index``, kept under ``name``."""
        return self._curves.objects[index].memo(name, build)

    # ------------------------------------------------------------------ files

    def validate(self, source: str = "<scene>") -> None:
        """:meth:`viewer.scene.Scene.validate`, without building again the curves this
        document has built (each from its spec as it is now).

        Raises
        ------
        viewer.scene.SceneError
        """
        from viewer.scene.model import validate_scene

        self.update()
        objects = self._curves.objects
        validate_scene(self.scene, source,
                       built={i: o._built for i, o in enumerate(objects) if o.is_built})
        for obj in objects:
            obj.validated = obj.revision

    def dumps(self) -> str:
        """The scene's file text (:meth:`viewer.scene.Scene.dumps`), validated by
        :meth:`validate`; each curve's text is kept per revision, so only the curves
        changed since the last call are written out again."""
        from viewer.scene.model import curve_text

        self.validate()
        objects = self._curves.objects

        def text(index: int, spec: Any) -> str:
            return objects[index].memo("file text", lambda: curve_text(spec))

        return self.scene.dumps(validated=True, curve_texts=text)

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the scene file atomically (as :meth:`viewer.scene.Scene.save` does) from
        :meth:`dumps`: what is unchanged since the last save is neither checked nor
        written out again."""
        from viewer.scene.model import _atomic_write

        _atomic_write(os.fspath(path), self.dumps().encode("utf-8"))
