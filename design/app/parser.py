"""The command line's argument parser: errors as one line (``UsageError``), options given
once. Light on purpose: the command line builds it before it imports any command."""

from __future__ import annotations

import argparse
from typing import Any

from pardesign.errors import UsageError


def _given_once(namespace: argparse.Namespace, dest: str, option_string: str | None, value: str | None) -> None:
    """Record that an option was given (with its ``value``, or None for a flag), refusing
    a second time: argparse would keep the last value silently (``--pose A --pose B``
    would analyse B)."""
    given = namespace.__dict__.setdefault("_given_options", {})
    if dest in given:
        both = f" ({given[dest]!r} and {value!r})" if value is not None else ""
        raise UsageError(f"{option_string} is given twice{both}; give it once")
    given[dest] = value


class StoreOnce(argparse._StoreAction):
    """argparse's ``store``, refusing an option given twice."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, values: Any,
                 option_string: str | None = None) -> None:
        _given_once(namespace, self.dest, option_string, values)
        super().__call__(parser, namespace, values, option_string)


class StoreTrueOnce(argparse._StoreTrueAction):
    """argparse's ``store_true``, refusing a flag given twice (a typing slip, or two
    scripts' options merged: said, not absorbed)."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, values: Any,
                 option_string: str | None = None) -> None:
        _given_once(namespace, self.dest, option_string, None)
        super().__call__(parser, namespace, values, option_string)


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line (``UsageError``), no usage block, and
    whose single-valued options may be given once (``StoreOnce``)."""

    def __init__(self, *args: Any, **kwargs: Any):
        super().__init__(*args, **kwargs)
        self.register("action", None, StoreOnce)  # argument groups share this registry
        self.register("action", "store", StoreOnce)
        self.register("action", "store_true", StoreTrueOnce)

    def error(self, message: str) -> None:  # type: ignore[override]
        raise UsageError(f"{self.prog}: {message}")

    def parse_known_args(self, args: Any = None, namespace: Any = None) -> Any:
        parsed, rest = super().parse_known_args(args, namespace)
        parsed.__dict__.pop("_given_options", None)  # bookkeeping of StoreOnce, no option
        return parsed, rest
