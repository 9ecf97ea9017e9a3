"""The one family of result types: what every public function and method of dsac returns.

Each result is a frozen dataclass deriving from :class:`Result`, and follows these rules (the
tests in ``tests/test_results.py`` check every type of the family):

- its docstring has a numpydoc ``Attributes`` section naming every field, with its units;
- ``status`` (where there is one) is a name, a ``str`` from a tuple the docstring names; an
  integer code appears only inside an array, with the names its attribute documents;
- ``flags`` are names too (a tuple of ``str``), never a bit mask;
- :meth:`Result.to_dict` gives plain Python values (for JSON: arrays become lists, nested
  results dicts); a type a user would tabulate adds ``to_xarray()``.
"""

from __future__ import annotations

from dataclasses import fields
from typing import Any, ClassVar

import numpy as np

#: every result type, in the order they were defined (filled by ``Result.__init_subclass__``)
FAMILY: list[type] = []


def plain(value: Any) -> Any:
    """``value`` as plain Python: arrays and tuples as lists, numpy scalars as Python numbers,
    results as dicts (NaN stays a float: JSON writers decide how to spell it)."""
    if isinstance(value, Result):
        return value.to_dict()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    return value


class Result:
    """The base of the family: :meth:`to_dict`, and :attr:`ok` where there is a ``status``.

    A subclass is declared ``@dataclass(frozen=True)``; fields listed in ``_omit_if_none``
    (optional parts, such as a Jacobian asked for) are left out of :meth:`to_dict` when None.
    """

    _omit_if_none: ClassVar[tuple[str, ...]] = ()

    def __init_subclass__(cls, **kw: Any) -> None:
        super().__init_subclass__(**kw)
        FAMILY.append(cls)

    @property
    def ok(self) -> bool:
        """True when the result's ``status`` is "ok"."""
        return getattr(self, "status", "ok") == "ok"

    def to_dict(self) -> dict[str, Any]:
        """Every field by name, as plain Python values (see :func:`plain`)."""
        out = {}
        for f in fields(self):  # type: ignore[arg-type]
            v = getattr(self, f.name)
            if v is None and f.name in self._omit_if_none:
                continue
            out[f.name] = plain(v)
        return out

