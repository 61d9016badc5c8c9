"""State records of the 1 kHz loop, shared between Python and its compiled kernels.

The loop (pilot body -> mapping -> controller -> MuJoCo -> haptics, 1000 times per simulated
second) runs as numba-compiled functions: in Python its per-step cost was about 1.5 times the
physics (issue 6). Each part of the loop keeps its state and constants in a :class:`Record`: a
one-element numpy structured array that the kernels read and write in place through
``record.array``, and whose fields Python reads and writes as attributes.

A subclass declares its fields as annotated class attributes with defaults, like a dataclass:
``float``, ``int`` and ``bool`` scalars, and fixed-length ``tuple`` vectors (of ints if every
default is an int, else of floats).
"""

from __future__ import annotations

import inspect
import warnings
from typing import Any, ClassVar

import numba
import numpy as np
from numba.core.errors import NumbaExperimentalFeatureWarning

jit = numba.njit(cache=True)
"""How the loop's kernels are compiled: to machine code, cached on disk between processes."""

# A kernel written for a record (BodyConstants) also runs on the records that extend it (the
# controller's): they share the leading fields, hence the offsets. Numba calls this subtyping.
warnings.filterwarnings("ignore", "Record.*considered a subtype", NumbaExperimentalFeatureWarning)

_KINDS = ("float", "int", "bool", "tuple")  # the annotations that declare a field


class Record:
    """Named fields in one element of a structured array (``array``) that compiled kernels share.

    Scalar fields read as Python scalars through a ctypes view of the same memory (numpy's own
    scalar access costs ten times more, and Python reads a few dozen fields per pilot step);
    vector fields read as writable numpy views. Both write through.
    """

    _defaults: ClassVar[dict[str, Any]] = {}
    dtype: ClassVar[np.dtype]

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        defaults = dict(cls._defaults)
        for name, kind in inspect.get_annotations(cls).items():
            if kind in _KINDS:
                defaults[name] = cls.__dict__[name]
                setattr(cls, name, _vector(name) if isinstance(defaults[name], tuple) else _scalar(name))
        cls._defaults = defaults
        spec = []
        for name, value in defaults.items():
            if isinstance(value, tuple):
                kind = np.int64 if all(isinstance(v, int) for v in value) else np.float64
                spec.append((name, kind, (len(value),)))
            else:
                spec.append((name, {bool: np.bool_, int: np.int64}.get(type(value), np.float64)))
        cls.dtype = np.dtype(spec)
        cls._ctype = np.ctypeslib.as_ctypes_type(cls.dtype)

    def __init__(self, **values: Any) -> None:
        unknown = set(values) - set(self._defaults)
        if unknown:
            raise TypeError(f"{type(self).__name__} has no field(s) {sorted(unknown)}")
        self.array = np.zeros(1, self.dtype)
        self._c = self._ctype.from_buffer(self.array)
        for name, value in {**self._defaults, **values}.items():
            self.array[name][0] = value

    def __getstate__(self) -> dict[str, Any]:
        return {k: v for k, v in self.__dict__.items() if k != "_c"}  # a view: rebuilt on load

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._c = self._ctype.from_buffer(self.array)

    def fields(self) -> dict[str, Any]:
        """All fields as a dict of Python values (vectors as lists)."""
        return dict(zip(self.dtype.names, self.array[0].tolist(), strict=True))

    def __repr__(self) -> str:
        return f"{type(self).__name__}({', '.join(f'{k}={v!r}' for k, v in self.fields().items())})"


def _scalar(name: str) -> property:
    def get(self: Record) -> Any:
        return getattr(self._c, name)

    def put(self: Record, value: Any) -> None:
        setattr(self._c, name, value)

    return property(get, put, doc=f"the record's field {name!r}")


def _vector(name: str) -> property:
    def get(self: Record) -> np.ndarray:
        return self.array[name][0]

    def put(self: Record, value: Any) -> None:
        self.array[name][0] = value

    return property(get, put, doc=f"the record's vector field {name!r}")
