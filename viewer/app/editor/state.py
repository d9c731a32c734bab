"""What the editor's parts share: the selection, and whether the view must be drawn again.

The :class:`~viewer.app.editor.session.Session` (document, history, files) records the
selection with each undo step and clears it when a new scene comes in; the
:class:`~viewer.app.editor.controller.Controller` (events, drags) and the
:class:`~viewer.app.editor.edits.Edits` (curve edits) set it. Each holds the one
:class:`EditState`; :class:`Shared` lets a part read another's attribute by its own name.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .picking import Pick
from .surface_edit import NetPick

__all__ = ["EditState", "Shared"]


@dataclass
class EditState:
    """The selection and the redraw flag, one for all of an editor's parts.

    Attributes
    ----------
    selection : Pick or None
        The selected key (and the curve that number keys and parameters act on).
    surface_selection : NetPick or None
        The surface net point last grabbed, for the panel.
    current_curve : int
        The curve edits act on when no key is selected.
    hover : Pick or None
        What a click at the cursor would pick.
    view_changed : bool
        Something on screen changed since the window last drew (it resets this).

    Examples
    --------
    >>> state = EditState()
    >>> state.forget(); state.selection, state.current_curve, state.view_changed
    (None, 0, True)
    """

    selection: Pick | None = None
    surface_selection: NetPick | None = None
    current_curve: int = 0
    hover: Pick | None = None
    view_changed: bool = True

    def forget(self) -> None:
        """A new scene came in: nothing of it is selected, its first curve is current."""
        self.selection = self.hover = self.surface_selection = None
        self.current_curve = 0
        self.view_changed = True


class Shared:
    """An attribute of one object that another part holds: ``name = Shared("part")``
    reads and writes ``self.part.name``.

    Examples
    --------
    >>> class Part:
    ...     status = Shared("state")
    ...     def __init__(self, state): self.state = state
    >>> class Holder: status = "idle"
    >>> part = Part(Holder()); part.status = "busy"; part.state.status
    'busy'
    """

    def __init__(self, part: str) -> None:
        self.part = part
        self.name = ""

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def __get__(self, obj: Any, owner: type | None = None) -> Any:
        if obj is None:
            return self
        return getattr(getattr(obj, self.part), self.name)

    def __set__(self, obj: Any, value: Any) -> None:
        setattr(getattr(obj, self.part), self.name, value)
