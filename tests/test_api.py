"""The public API: explicit sorted __all__, every parameter documented, one error root."""

from __future__ import annotations

import importlib
import inspect
import pkgutil

import pytest

import fjmanip
from fjmanip import errors

MODULES = [
    importlib.import_module(m.name)
    for m in pkgutil.walk_packages(fjmanip.__path__, "fjmanip.")
    if not m.name.endswith("__main__") and not m.name.split(".")[-1].startswith("_")
]


@pytest.mark.parametrize("module", MODULES, ids=lambda m: m.__name__)
def test_every_module_declares_a_sorted_all(module):
    names = getattr(module, "__all__", None)
    assert names is not None, f"{module.__name__} has no __all__"

    # ruff's RUF022 order: CONSTANTS, then Classes, then functions, each alphabetical
    def key(n):
        return (0 if n.isupper() else 1 if n[:1].isupper() else 2, n)

    assert list(names) == sorted(names, key=key), f"{module.__name__}.__all__ is not sorted"
    for name in names:
        assert hasattr(module, name), f"{module.__name__}.__all__ names missing {name!r}"


def _public_callables():
    for name in fjmanip.__all__:
        obj = getattr(fjmanip, name)
        if inspect.isclass(obj) or inspect.isfunction(obj):
            yield name, obj


@pytest.mark.parametrize(("name", "obj"), list(_public_callables()), ids=lambda v: str(v)[:40])
def test_every_parameter_is_documented(name, obj):
    target = obj.__init__ if inspect.isclass(obj) else obj
    if getattr(target, "__module__", "").split(".")[0] != "fjmanip":
        return  # constructor inherited from the standard library
    doc = inspect.getdoc(obj) or ""
    if inspect.isclass(obj):
        doc += inspect.getdoc(obj.__init__) or ""
    params = [p for p in inspect.signature(target).parameters if p not in ("self", "cls")]
    params = [p for p in params if not p.startswith("_")]
    missing = [p for p in params if p not in doc and p.lstrip("*") not in doc]
    assert not missing, f"{name}: undocumented parameters {missing}"


def test_every_error_derives_from_the_root_and_a_builtin():
    for name in errors.__all__:
        cls = getattr(errors, name)
        if issubclass(cls, Warning):
            assert issubclass(cls, errors.FjmanipWarning) and issubclass(cls, UserWarning)
            continue
        assert issubclass(cls, errors.FjmanipError)
        if cls is not errors.FjmanipError:
            builtins = [b for b in cls.__mro__ if b.__module__ == "builtins"]
            assert len(builtins) > 2, f"{name} does not inherit a specific built-in"
