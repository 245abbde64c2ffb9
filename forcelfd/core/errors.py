"""The one exception type that forcelfd raises for bad input.

Every problem with what a user gave us (a file, a column, a parameter, a model file) is reported as a
:class:`ForceLfDError` whose message names the thing that is wrong and what was expected.  The command
line turns it into one line on stderr (``forcelfd: error: ...``) and exit status 2.
"""

from __future__ import annotations

__all__ = ["ForceLfDError", "strict_keywords"]


class ForceLfDError(ValueError):
    """Bad input to forcelfd: the message names the file, row, column or parameter and the expectation."""


def strict_keywords(cls: type) -> type:
    """Make a dataclass's constructor reject an unknown keyword with a :class:`ForceLfDError` (not a TypeError).

    The message names the keyword, suggests the closest parameter and lists them all, e.g.
    ``PipelineConfig: unknown parameter 'tolerence' (did you mean 'tolerance'?)``.
    """
    import dataclasses
    import difflib
    import functools

    init = cls.__init__
    known = [f.name for f in dataclasses.fields(cls) if f.init]

    @functools.wraps(init)
    def __init__(self, *args, **kwargs):
        unknown = [k for k in kwargs if k not in known]
        if unknown:
            close = difflib.get_close_matches(unknown[0], known, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise ForceLfDError(f"{cls.__name__}: unknown parameter {unknown[0]!r}{hint}; expected some of "
                                f"{', '.join(known)}")
        if len(args) > len(known):
            raise ForceLfDError(f"{cls.__name__}: at most {len(known)} positional parameters, got {len(args)}")
        init(self, *args, **kwargs)

    cls.__init__ = __init__
    return cls
