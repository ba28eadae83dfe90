"""The registry of declared mechanisms: one module per mechanism, one entry per name; the
mechanisms installed packages register (entry-point group ``pardesign.mechanisms``); and
declarations in a user's Python file (``path/to/file.py:NAME``)."""

from __future__ import annotations

import copyreg
import dataclasses
import hashlib
import importlib.util
import sys
import warnings
from pathlib import Path
from typing import Any, Callable

from pardesign.model.declaration import MechanismDeclaration
from pardesign.errors import DeclarationError, UnknownMechanismError, did_you_mean

ENTRY_POINT_GROUP = "pardesign.mechanisms"
"""The entry-point group of installed packages' mechanisms: ``NAME = "package.module:Declaration"``
(a declaration class, an instance, or a function returning one; its ``name`` is ``NAME``)."""


def _factories() -> dict[str, Callable[[], MechanismDeclaration]]:
    from pardesign.mechanisms.ankle_uprs import AnkleUpr, AnkleUprs
    from pardesign.mechanisms.puu3 import Puu3
    from pardesign.mechanisms.spm import AgileEye, SpmCoaxial
    from pardesign.mechanisms.delta import Delta, Delta4
    from pardesign.mechanisms.planar import FiveBar, Rpr3
    from pardesign.mechanisms.ups3s import Ups3s
    from pardesign.mechanisms.stewart import HexapodRus, Stewart
    from pardesign.mechanisms.pentapod import PentapodUpu

    built_in: dict[str, Callable[[], MechanismDeclaration]] = {
        cls.name: cls for cls in (AnkleUprs, Puu3, Ups3s, SpmCoaxial, AgileEye, AnkleUpr, Rpr3, FiveBar, Delta, Stewart, HexapodRus,
                                                            PentapodUpu, Delta4)}
    return built_in | {name: factory for name, factory in _plugins().items() if name not in built_in}


_PLUGINS: dict[tuple[str, ...], dict[str, Callable[[], MechanismDeclaration]]] = {}


def _plugins() -> dict[str, Callable[[], MechanismDeclaration]]:
    """The mechanisms of installed packages (entry points), loaded when asked for. Found once
    per ``sys.path`` (reading every distribution's metadata costs about 10 ms)."""
    key = tuple(sys.path)
    if key not in _PLUGINS:
        _PLUGINS.clear()
        _PLUGINS[key] = _discover_plugins()
    return _PLUGINS[key]


def _discover_plugins() -> dict[str, Callable[[], MechanismDeclaration]]:
    from importlib.metadata import entry_points

    built_in = {"ankle_uprs", "puu3", "ups3s", "spm_coaxial", "agile_eye", "ankle_upr", "rpr3", "fivebar", "delta", "stewart", "hexapod_rus",
                "pentapod_upu", "delta4"}
    out: dict[str, Callable[[], MechanismDeclaration]] = {}
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        if ep.name in built_in or ep.name in out:
            warnings.warn(f"entry point {ep.name} = {ep.value} ({ENTRY_POINT_GROUP}) is ignored: the name is taken", stacklevel=2)
            continue
        out[ep.name] = _entry_point_factory(ep)
    return out


def _entry_point_factory(ep: Any) -> Callable[[], MechanismDeclaration]:
    def factory() -> MechanismDeclaration:
        return _declaration_of(ep.load, f"entry point {ep.name} = {ep.value}", ep.name)
    return factory


def _declaration_of(load: Callable[[], Any], where: str, name: str | None) -> MechanismDeclaration:
    """The declaration ``load()`` gives (a class, an instance or a function returning one)."""
    try:
        obj: Any = load()
        if isinstance(obj, type) and issubclass(obj, MechanismDeclaration):
            obj = obj()  # type: ignore[call-arg]  # a concrete declaration's fields all have defaults
        elif callable(obj) and not isinstance(obj, MechanismDeclaration):
            obj = obj()
    except Exception as e:  # the user's code: its error, named, in one line
        raise DeclarationError(f"{where}: loading it raised {type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}") from None
    if not isinstance(obj, MechanismDeclaration):
        raise DeclarationError(f"{where} is a {type(obj).__name__}, not a mechanism declaration (a MechanismDeclaration "
                               "subclass or instance)")
    if name is not None and obj.name != name:
        raise DeclarationError(f"{where}: the declaration is named {obj.name!r}, not {name!r}")
    return obj


def _reducer(text: str) -> Callable[[MechanismDeclaration], tuple]:
    def reduce(decl: MechanismDeclaration) -> tuple:
        fields = {f.name: getattr(decl, f.name) for f in dataclasses.fields(decl) if f.init}
        return (_from_file_again, (text, type(decl).__name__, fields))
    return reduce


def _from_file_again(text: str, cls_name: str, fields: dict[str, Any]) -> MechanismDeclaration:
    """Unpickling a declaration of a user's file: the file imported again, the class's value
    rebuilt with the same fields."""
    path_text, _, _ = text.rpartition(":")
    from_file(text)  # imports the module (once per content)
    module = next(m for n, m in sys.modules.items() if n.startswith("pardesign_user_") and getattr(m, "__file__", None)
                  and Path(str(m.__file__)).resolve() == Path(path_text).resolve() and hasattr(m, cls_name))
    return getattr(module, cls_name)(**fields)


def is_declaration_file(text: str) -> bool:
    """Whether a mechanism argument names a declaration in a Python file (``file.py:NAME``)."""
    path, sep, attr = text.rpartition(":")
    return bool(sep) and path.lower().endswith(".py") and bool(attr)


def from_file(text: str) -> MechanismDeclaration:
    """The declaration ``NAME`` of the Python file in ``path/to/file.py:NAME``: a
    ``MechanismDeclaration`` subclass or instance (or a function returning one). The file
    is imported as a module (it is the user's code), once per content."""
    path_text, _, attr = text.rpartition(":")
    path = Path(path_text)
    if not path.is_file():
        raise UnknownMechanismError(f"declaration file {path_text!r} does not exist (or is not a file)")
    data = path.read_bytes()
    module_name = f"pardesign_user_{path.stem}_{hashlib.sha256(data).hexdigest()[:12]}"  # an edited file is a new module
    module = sys.modules.get(module_name)
    if module is None:
        spec = importlib.util.spec_from_file_location(module_name, path)
        if spec is None or spec.loader is None:
            raise UnknownMechanismError(f"{path_text}: not a Python file that can be imported")
        module = importlib.util.module_from_spec(spec)
        sys.modules[module_name] = module  # dataclasses look their module up while the file runs
        try:
            spec.loader.exec_module(module)
        except SystemExit as e:
            del sys.modules[module_name]
            raise DeclarationError(f"{path_text}: importing it called sys.exit({e.code!r}); a declaration file defines "
                                   "declarations and runs nothing") from None
        except Exception as e:  # the user's code: its error, named, in one line
            del sys.modules[module_name]
            raise DeclarationError(f"{path_text}: importing it raised {type(e).__name__}: "
                                   f"{str(e).splitlines()[0] if str(e) else ''}") from None
    declared = sorted(n for n, v in vars(module).items() if isinstance(v, type) and issubclass(v, MechanismDeclaration)
                      and v is not MechanismDeclaration and v.__module__ == module_name)
    for cls_name in declared:  # a copy for a worker process imports the file again there (its module is not importable)
        copyreg.pickle(getattr(module, cls_name), _reducer(text))
    if not hasattr(module, attr):
        raise UnknownMechanismError(f"{path_text} has no {attr!r}{did_you_mean(attr, declared)}; declarations there: "
                                    f"{', '.join(declared) or 'none'}")
    decl = _declaration_of(lambda: getattr(module, attr), text, None)
    from pardesign.model.declaration import Builder

    try:  # the user's build, tried once at the defaults: its error named here, not deep in a model
        decl.build(Builder(), decl.defaults())
    except Exception as e:  # the user's code: its error, named, in one line
        raise DeclarationError(f"{text}: its build() raised {type(e).__name__}: "
                               f"{str(e).splitlines()[0] if str(e) else ''}") from None
    return decl


DEFAULT_MECHANISM = "ankle_uprs"


def names() -> list[str]:
    """Registered mechanism names, in registry order."""
    return list(_factories())


def get(name: str) -> MechanismDeclaration:
    """A fresh declaration of the named mechanism."""
    if isinstance(name, str) and is_declaration_file(name):
        return from_file(name)
    factories = _factories()
    if not isinstance(name, str):
        raise UnknownMechanismError(f"a mechanism name is a str, not {type(name).__name__} {name!r}; allowed: {', '.join(factories)}")
    if name not in factories and name.lower().endswith(".py"):
        raise UnknownMechanismError(f"{name!r} is a Python file: name the declaration in it, {name}:NAME")
    if name not in factories and name.lower().endswith(".xml"):
        raise UnknownMechanismError(f"{name!r} is a file name, not a registered mechanism: read an MJCF file with "
                                    f"pardesign.io.from_mjcf({name!r}); registered: {', '.join(factories)}")
    if name not in factories:
        raise UnknownMechanismError(f"unknown mechanism {name!r}{did_you_mean(name, list(factories))}; "
                                    f"allowed: {', '.join(factories)}")
    return factories[name]()
