"""The schema of the notebooks' records: the keys that ``README.md``'s generated sections read, typed.

A notebook writes its key numbers as a JSON record (:func:`forcelfd.core.report.write_record`, with
``schema=``); ``forcelfd reproduce`` copies the full-run ones to ``results/<notebook>.json`` and renders the
README's tables from them (:mod:`forcelfd.tooling.readme`).  The :class:`typing.TypedDict` classes below name the
keys both sides rely on, with their JSON types; :func:`check_record` checks a record against one, so that a
notebook that stops writing a key fails when it writes the record, not when the README is generated.  A record
may hold more keys than its schema (the numbers a notebook quotes, or a later notebook reads).
"""

from __future__ import annotations

import typing
from collections.abc import Mapping
from typing import NotRequired, TypedDict

from .errors import ForceLfDError

__all__ = [
    "BenchmarkRecord",
    "ClosingTheLoopRecord",
    "LasaBenchmarkRecord",
    "MethodComparisonRecord",
    "OverSeedsRecord",
    "PaperSummaryRecord",
    "RECORD_SCHEMAS",
    "check_record",
]


class PaperSummaryRecord(TypedDict):
    """Notebook 10: the paper's experiments in each decoding variant."""

    test_trial: str  #: the paper split's test trial
    variants: list  #: the decoding variants run
    rows: list  #: one row per experiment x variant (``forcelfd.evaluation.experiments.run_paper_experiments``)


class MethodComparisonRecord(TypedDict):
    """Notebook 12: the learners compared on the embedded data (per-axis position RMSE [mm])."""

    reduced: bool
    n_trials: int
    paper_test_trial: str
    paper_protocol_rmse_axis_mm: dict  #: {method: RMSE on the paper's test trial}
    loo_rmse_axis_mm_mean: dict  #: {method: mean over leave-one-trial-out folds}
    loo_rmse_axis_mm_std: dict  #: {method: sd over the folds}
    loo_failed: dict  #: {method: failed folds}


class LasaBenchmarkRecord(TypedDict):
    """Notebook 13: the learners on the LASA shapes (per-axis position RMSE [mm]), per group of shapes."""

    reduced: bool
    n_single: int  #: single-pattern shapes run
    n_multi: int  #: multi-pattern shapes run
    loo_rmse_axis_mm_mean: dict  #: {group: {method: mean}}
    loo_rmse_axis_mm_std: dict  #: {group: {method: sd}}
    loo_failed: dict  #: {group: {method: failed folds}}
    literature: dict  #: §5, in sample from each start: ``methods``, ``n_shapes``, ``table`` {method: {column: value}}


class BenchmarkRecord(TypedDict):
    """Notebook 14: the benchmark's summary, the HMM family's place under a prefix, LASA apart, followability."""

    reduced: bool
    datasets: list
    methods: list
    summary: list  #: rows of ``forcelfd.evaluation.benchmark.summarise`` (means and sds)
    hmm_place: list
    lasa_patterns: dict  #: {"<dataset>/<method>": {column: value}}
    followable: dict  #: {"<dataset>/<method>": {column: value}}
    prefix: dict  #: ``given``, ``datasets``, ``claims``, ``place`` (rows) and ``summary``


class ClosingTheLoopRecord(TypedDict):
    """Notebook 15: the references executed in MuJoCo (the stylus; the 7-DoF Panda's ceiling when run)."""

    reduced: bool
    datasets: list
    methods: list
    ceiling: dict  #: each embedded trial replayed as its own reference (the stylus)
    summary: list  #: rows of ``summarise`` over the executed metrics
    panda_ceiling: NotRequired[dict]  #: the same ceiling on the Panda


class OverSeedsRecord(TypedDict):
    """Notebook 16: the benchmark on the simulated datasets at several simulator seeds."""

    reduced: bool
    datasets: list
    methods: list
    seeds: list
    over_seeds: dict  #: {"<dataset>/<method>": {metric, metric_sd, metric_first, ...}}


#: The schema of each README-read record, by its notebook (``results/<name>.json``).
RECORD_SCHEMAS: dict[str, type] = {
    "10_summary": PaperSummaryRecord,
    "12_method_comparison": MethodComparisonRecord,
    "13_lasa_benchmark": LasaBenchmarkRecord,
    "14_benchmark": BenchmarkRecord,
    "15_closing_the_loop": ClosingTheLoopRecord,
    "16_over_seeds": OverSeedsRecord,
}

_JSON_TYPES: dict[type, tuple[type, ...]] = {
    str: (str,), int: (int,), float: (int, float), bool: (bool,), list: (list, tuple), dict: (Mapping,),
}


def check_record(record: Mapping, schema: type, where: str = "record") -> None:
    """Check that ``record`` has every required key of the TypedDict ``schema``, each of its JSON type.

    Raises
    ------
    ForceLfDError
        Naming ``where``, the schema and every missing or mistyped key.
    """
    if not isinstance(record, Mapping):
        raise ForceLfDError(f"{where}: a record is a mapping, got {type(record).__name__}")
    hints = typing.get_type_hints(schema)
    required = getattr(schema, "__required_keys__", frozenset(hints))
    problems = []
    for key, hint in hints.items():
        if key not in record:
            if key in required:
                problems.append(f"{key!r} missing")
            continue
        kinds = _JSON_TYPES[typing.get_origin(hint) or hint]
        value = record[key]
        if not isinstance(value, kinds) or (isinstance(value, bool) and bool not in kinds):
            problems.append(f"{key!r} is {type(value).__name__}, expected {hint.__name__}")
    if problems:
        raise ForceLfDError(f"{where} does not follow {schema.__name__} ({schema.__module__}): {'; '.join(problems)}")
