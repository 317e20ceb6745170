"""wmrid: calibrate and identify the physical parameters of wheeled mobile robots from their logs.

The functions are the C++ library's entry points (pybind11). Each job returns the dict of the JSON
the matching ``wmrid`` command prints, so a script sees the same fields and numbers as the
command line. Errors raise :class:`InputError` (a ``ValueError`` whose message names the file,
line, column or key), :class:`NoUsableResult` (a ``RuntimeError``: valid input, no result) or
``ValueError`` for a bad argument.
"""
from ._wmrid import *  # noqa: F401,F403
from ._wmrid import InputError, NoUsableResult  # noqa: F401

__all__ = [name for name in dir() if not name.startswith("_")]
