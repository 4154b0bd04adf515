"""Attributes of a package imported on first use (PEP 562): ``import fahpnav`` and
``import fahpnav.sim`` stay light (no numba, scipy.spatial), so that ``fahpnav --help``,
``fahpnav weights`` and a mistyped option answer in a fraction of a second instead of after
the 1.2 s the simulator's imports take (docs/benchmarks.md, "Start-up"). The names are the
same as before, and ``from fahpnav import run`` works as it did."""

from __future__ import annotations

import importlib
from collections.abc import Callable


def exports(package: str, where: dict[str, str]
            ) -> tuple[Callable[[str], object], Callable[[], list[str]]]:
    """``(__getattr__, __dir__)`` for ``package``: ``where`` maps each lazy name to its
    module, relative to the package (``".engine"``)."""

    def __getattr__(name: str) -> object:
        if name not in where:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(where[name], package), name)
        importlib.import_module(package).__dict__[name] = value  # once: later lookups direct
        return value

    def __dir__() -> list[str]:  # the module's own (dunders, submodules) and the lazy ones
        return sorted({*vars(importlib.import_module(package)), *where})

    return __getattr__, __dir__
