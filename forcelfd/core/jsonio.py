"""JSON helpers: reading with a bound on nesting depth (every file the user gives us), and
:func:`jsonable`, the one conversion of NumPy values and containers to JSON types (records, sweeps, models).

Python's parser gives up on deep nesting with ``RecursionError`` only when the depth exceeds the
interpreter's current recursion limit, which other libraries may raise; a file nested thousands of levels
deep would then be accepted and fail later somewhere else.  ``loads`` checks the depth first, with a fixed
limit far above anything forcelfd's files need, so the outcome never depends on the interpreter's state.
"""

from __future__ import annotations

import json
import re

import numpy as np

from .errors import ForceLfDError

__all__ = ["MAX_DEPTH", "MAX_INT_DIGITS", "jsonable", "loads", "nesting_depth"]

#: Deepest nesting of lists and objects accepted (forcelfd's own files nest at most 4 levels).
MAX_DEPTH = 64

_STRING = re.compile(r'"(?:[^"\\]|\\.)*"', re.DOTALL)


def nesting_depth(text: str) -> int:
    """Largest nesting depth of ``[``/``{`` in JSON ``text``, ignoring brackets inside strings."""
    if "[" not in text and "{" not in text:
        return 0
    code = np.frombuffer(_STRING.sub('""', text).encode("utf-8", "surrogatepass"), dtype=np.uint8)
    step = np.isin(code, (ord("["), ord("{"))).astype(np.int64) - np.isin(code, (ord("]"), ord("}")))
    return int(np.cumsum(step).max(initial=0))


def loads(text: str, source: str) -> object:
    """``json.loads(text)``, refusing nesting deeper than :data:`MAX_DEPTH`.

    Parameters
    ----------
    text : str
        The JSON document.
    source : str
        What the text is (a file path, "configuration"), used to start error messages.

    Raises
    ------
    ForceLfDError
        ``"<source>: cannot read the JSON: ..."`` when the nesting is too deep, an object repeats a key (the
        last would silently win) or an integer has more than :data:`MAX_INT_DIGITS` digits;
        ``json.JSONDecodeError`` propagates unchanged for the caller to report with its line and column.
    """
    depth = nesting_depth(text)
    if depth > MAX_DEPTH:
        raise ForceLfDError(
            f"{source}: cannot read the JSON: it is nested {depth} levels deep (lists or objects inside each "
            f"other); at most {MAX_DEPTH} are accepted"
        )
    try:
        return json.loads(text, object_pairs_hook=lambda pairs: _unique_keys(pairs, source),
                          parse_int=lambda digits: _integer(digits, source))
    except RecursionError:  # only if the interpreter's recursion limit is below MAX_DEPTH
        raise ForceLfDError(f"{source}: cannot read the JSON: it is nested too deeply") from None


#: Most digits of a JSON integer: Python's own integer string conversion limit (beyond it ``int()`` raises a
#: ValueError; a value of that size is refused by whatever range check reads it, with its own message).
MAX_INT_DIGITS = 4300


def _integer(digits: str, source: str) -> int:
    if len(digits.lstrip("-")) > MAX_INT_DIGITS:
        raise ForceLfDError(f"{source}: cannot read the JSON: an integer of {len(digits.lstrip('-')):,} digits; at "
                            f"most {MAX_INT_DIGITS:,} are accepted")
    return int(digits)


def _unique_keys(pairs: list[tuple[str, object]], source: str) -> dict:
    out: dict = {}
    for key, value in pairs:
        if key in out:
            raise ForceLfDError(f"{source}: cannot read the JSON: the key {key!r} appears twice in one object (which "
                                "one was meant?)")
        out[key] = value
    return out


def jsonable(v: object) -> object:
    """``v`` with NumPy scalars and arrays, tuples and mappings turned into JSON types (recursively)."""
    from collections.abc import Mapping

    if isinstance(v, np.bool_):
        return bool(v)
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, np.floating):
        return float(v)
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, Mapping):
        return {str(k): jsonable(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [jsonable(x) for x in v]
    return v
