"""The public API: explicit sorted __all__, every parameter documented, one error root."""

from __future__ import annotations

import dataclasses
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


def _documented_parameters(doc: str, sections: tuple[str, ...] = ("Parameters",)) -> set[str]:
    """Names in the numpydoc ``Parameters`` section (or the given ones) of a docstring."""
    lines = doc.splitlines()
    names: set[str] = set()
    for k, line in enumerate(lines[:-1]):
        if line.strip() in sections and set(lines[k + 1].strip()) == {"-"}:
            body = lines[k + 2 :]
            indent = len(body[0]) - len(body[0].lstrip()) if body else 0
            for i, item in enumerate(body):
                if i + 1 < len(body) and body[i + 1].strip() and set(body[i + 1].strip()) == {"-"}:
                    break  # the next section's header
                if item.strip() and len(item) - len(item.lstrip()) == indent:
                    head = item.split(" : ")[0] if " : " in item else item.strip()
                    names.update(n.strip().lstrip("*") for n in head.split(","))
    return names


def _public_callables():
    for name in fjmanip.__all__:
        obj = getattr(fjmanip, name)
        if inspect.isfunction(obj):
            yield name, obj, inspect.getdoc(obj) or "", None
        elif inspect.isclass(obj) and not issubclass(obj, BaseException):
            init = obj.__init__
            if getattr(init, "__module__", "").startswith("fjmanip"):
                doc = (inspect.getdoc(obj) or "") + "\n" + (inspect.getdoc(init) or "")
                # a generated dataclass __init__ takes the documented attributes
                yield (
                    name,
                    init,
                    doc,
                    dataclasses.is_dataclass(obj) or None,
                )
            for mname, member in vars(obj).items():
                fn = member.__func__ if isinstance(member, classmethod | staticmethod) else member
                if mname.startswith("_") or not inspect.isfunction(fn):
                    continue
                # an override may rely on the documentation of the method it overrides
                docs = [inspect.getdoc(vars(c)[mname]) for c in obj.__mro__ if mname in vars(c)]
                yield f"{name}.{mname}", fn, "\n".join(d for d in docs if d), None


CALLABLES = list(_public_callables())


@pytest.mark.parametrize(("name", "fn", "doc", "dc"), CALLABLES, ids=[c[0] for c in CALLABLES])
def test_every_parameter_is_documented(name, fn, doc, dc):
    """Every parameter appears by name in the numpydoc Parameters section."""
    params = [p for p in inspect.signature(fn).parameters if p not in ("self", "cls")]
    params = [p for p in params if not p.startswith("_")]
    sections = ("Parameters", "Attributes") if dc else ("Parameters",)
    missing = [p for p in params if p not in _documented_parameters(doc, sections)]
    assert not missing, f"{name}: parameters missing from the Parameters section: {missing}"


def test_the_parameter_parser_is_strict():
    doc = (
        "Do it.\n\nParameters\n----------\nn, dt : int\n    Size and step.\n*args\n    More.\n"
        "\nReturns\n-------\nq : float\n    Not a parameter."
    )
    assert _documented_parameters(doc) == {"n", "dt", "args"}
    assert _documented_parameters("Mentions n and dt in prose only.") == set()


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
