"""State records of the 1 kHz loop, shared between Python and its compiled kernels.

The loop (pilot body -> mapping -> controller -> MuJoCo -> haptics, 1000 times per simulated
second) runs as numba-compiled functions: in Python its per-step cost was about 1.5 times the
physics (issue 6). Each part of the loop keeps its state and constants in a :class:`Record`: a
one-element numpy structured array that the kernels read and write in place through
``record.array``, and whose fields Python reads and writes as attributes.

A subclass declares its fields as annotated class attributes, like a dataclass: the annotation
gives the type, ``float``, ``int`` or ``bool`` for scalars and ``tuple`` for a vector of the
default's length (of ints if every default is an int, else of floats). A scalar declared without a
default is required: constants copied from the parameter objects (``teleop_env.params``) are
declared so, so that a record never holds a second default of a parameter.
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

_SCALARS = {"float": np.float64, "int": np.int64, "bool": np.bool_}  # with "tuple": declare a field
REQUIRED = object()
"""The default of a field declared without one: it must be given to the constructor."""


class Record:
    """Named fields in one element of a structured array (``array``) that compiled kernels share.

    Scalar fields read as Python scalars through a ctypes view of the same memory (numpy's own
    scalar access costs ten times more, and Python reads a few dozen fields per pilot step);
    vector fields read as writable numpy views. Both write through.
    """

    _fields: ClassVar[dict[str, tuple[str, Any]]] = {}  # name -> (annotation, default)
    dtype: ClassVar[np.dtype]
    # Set in a subclass's own namespace (before ``__init_subclass__``), a tag makes its dtype, and so
    # the numba type of its record, distinct from every other class's with the same fields.
    dtype_tag: ClassVar[str | None] = None

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        fields = dict(cls._fields)
        for name, kind in inspect.get_annotations(cls).items():
            kind = getattr(kind, "__name__", kind)  # a type, or its name under postponed annotations
            if kind in _SCALARS or kind == "tuple":
                if kind == "tuple" and name not in cls.__dict__:
                    raise TypeError(f"{cls.__name__}.{name}: a vector field needs a default (its length)")
                fields[name] = (kind, cls.__dict__.get(name, REQUIRED))
                setattr(cls, name, _vector(name) if kind == "tuple" else _scalar(name))
        cls._fields = fields
        spec = []
        for name, (kind, value) in fields.items():
            if kind == "tuple":
                vector_kind = np.int64 if all(isinstance(v, int) for v in value) else np.float64
                spec.append((name, vector_kind, (len(value),)))
            else:
                spec.append((name, _SCALARS[kind]))
        if cls.__dict__.get("dtype_tag"):  # a one-byte field that only names the record type
            spec.append((cls.dtype_tag, np.bool_))
        cls.dtype = np.dtype(spec)
        cls._ctype = np.ctypeslib.as_ctypes_type(cls.dtype)

    def __init__(self, **values: Any) -> None:
        unknown = set(values) - set(self._fields)
        if unknown:
            raise TypeError(f"{type(self).__name__} has no field(s) {sorted(unknown)}")
        missing = [n for n, (_, d) in self._fields.items() if d is REQUIRED and n not in values]
        if missing:
            raise TypeError(f"{type(self).__name__} needs the field(s) {missing}")
        self.array = np.zeros(1, self.dtype)
        self._c = self._ctype.from_buffer(self.array)
        for name, (_, default) in self._fields.items():
            self.array[name][0] = values.get(name, default)

    def __getstate__(self) -> dict[str, Any]:
        return {k: v for k, v in self.__dict__.items() if k != "_c"}  # a view: rebuilt on load

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._c = self._ctype.from_buffer(self.array)

    def __copy__(self) -> Record:
        """A shallow copy with its own record (a copy must not write into the original's)."""
        twin = object.__new__(type(self))
        twin.__setstate__({**self.__getstate__(), "array": self.array.copy()})
        return twin

    def fields(self) -> dict[str, Any]:
        """All fields as a dict of Python values (vectors as lists)."""
        values = dict(zip(self.dtype.names, self.array[0].tolist(), strict=True))
        return {name: values[name] for name in self._fields}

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
