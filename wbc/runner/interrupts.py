"""Recognising a Ctrl-C that reached the caller as another exception."""

from __future__ import annotations


def caused_by_interrupt(err: BaseException) -> bool:
    """Whether `err` is a KeyboardInterrupt or was raised because of one.

    A Ctrl-C during a compiled numba call can come out as numba's SystemError ("returned
    a result with an exception set"), the KeyboardInterrupt as its context; pydantic-core
    turns one into its serializer's error the same way.
    """
    seen: set[int] = set()
    current: BaseException | None = err
    while current is not None and id(current) not in seen:
        if isinstance(current, KeyboardInterrupt):
            return True
        seen.add(id(current))
        current = current.__cause__ or current.__context__
    return False
