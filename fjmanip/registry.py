"""Immutable registries: a family's members by name, with a helpful error for a typo.

A family (stiffness models, friction models, plants by coupling mode, steppers,
engines) lists its members in one :class:`Registry`. Adding a member to fjmanip is one
class plus one entry in its family's registry; a user extends a family without touching
fjmanip by building a new registry with :meth:`Registry.with_entries` and passing it
where a registry is accepted (e.g. :func:`fjmanip.motor.motor_layer_from_dict`).
Registries never change after construction, so there is no global mutable state.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from types import MappingProxyType
from typing import Generic, TypeVar

from .errors import UnknownNameError

__all__ = ["Registry"]

T = TypeVar("T")


class Registry(Mapping[str, T], Generic[T]):
    """A read-only mapping of names to the members of a family.

    Parameters
    ----------
    kind : str
        What the members are, for error messages (e.g. ``"stiffness model"``).
    entries : mapping of str to T
        The members by name, in the order they are listed.
    """

    def __init__(self, kind: str, entries: Mapping[str, T]) -> None:
        self._kind = kind
        self._entries: Mapping[str, T] = MappingProxyType(dict(entries))

    @property
    def kind(self) -> str:
        """What the members are."""
        return self._kind

    def __getitem__(self, name: str) -> T:
        try:
            return self._entries[name]
        except KeyError:
            raise UnknownNameError(self._kind, name, tuple(self._entries)) from None

    def __iter__(self) -> Iterator[str]:
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)

    def __repr__(self) -> str:
        return f"Registry({self._kind!r}, {list(self._entries)})"

    def lookup(self, name: str, where: str) -> T:
        """``self[name]``, with ``where`` (e.g. the TOML key) named in the error.

        Parameters
        ----------
        name : str
            The member's name.
        where : str
            Where the name was given, for the error message.
        """
        try:
            return self._entries[name]
        except KeyError:
            raise UnknownNameError(f"{self._kind} ({where})", name, tuple(self._entries)) from None

    def names(self) -> tuple[str, ...]:
        """The registered names, in order."""
        return tuple(self._entries)

    def with_entries(self, entries: Mapping[str, T]) -> Registry[T]:
        """A new registry with ``entries`` added (or replacing members of the same name).

        Parameters
        ----------
        entries : mapping of str to T
            The members to add.
        """
        return Registry(self._kind, {**self._entries, **entries})
