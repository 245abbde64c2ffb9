"""forcelfd's discrete HMM decoding along demonstrated transitions: a route, once taken, is kept.

The ``hmm`` learner's Viterbi path may move between any two states through the model's uniform pseudo-transitions;
where two routes cross a region, the most likely path can switch from one to the other mid-way, and a reference
that switches runs between them (measured on ``independent-routes`` over simulator seeds 0-4: ``hmm``'s references
enter the divider between the lanes in 0 / 30 / 30 / 70 / 0 % of the folds).  :class:`RouteHMM` is the same model
(the ``hmm`` variant, identical fit) whose generation decodes only along the transitions observed in training
(:meth:`forcelfd.method.pipeline.ForceLfD._observed_transitions`; the model's own when no such path exists), as
its prefix completion does.  The design was chosen on ``independent-routes`` (there it is in-sample); ``two-routes``,
``timing``, ``dwell`` and ``paper`` are its out-of-sample tests.  A saved model loads as a plain
:class:`~forcelfd.method.pipeline.ForceLfD` (the decoder is the learner's, not the file's).
"""

from __future__ import annotations

from ..method.pipeline import ForceLfD

__all__ = ["RouteHMM"]


class RouteHMM(ForceLfD):
    """:class:`~forcelfd.method.pipeline.ForceLfD` decoding along the transitions observed in training."""

    name = "hmm-routes"
    decode_transitions = "observed"
