"""An identification from start to end: the searches, the uncertainty at the optimum, before/after."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..executors import Executor
from .objective import RecordingFit, evaluate
from .problem import FitParameter, Problem
from .solver import Evaluation, Evaluator, Start, jacobian, search, starting_points
from .uncertainty import Identifiability, analyse


@dataclass
class Outcome:
    """What an identification found."""

    problem: Problem
    starts: list[Start]
    best: Start
    fitted: Identifiability  # the fitted parameters alone
    extended: Identifiability | None  # fitted + checked parameters, at the optimum
    before: list[RecordingFit]  # per recording, at the start (with series)
    after: list[RecordingFit]  # per recording, at the optimum (with series)
    history: list[Evaluation]  # every trial point of every start, in order
    resumed: int  # evaluations taken from the checkpoint
    evaluated: int  # evaluations run now

    def values(self) -> dict[str, float]:
        return self.problem.values(self.best.p)


def _analyse(
    problem: Problem, parameters: list[FitParameter], p: np.ndarray, jac: np.ndarray, residuals: np.ndarray
) -> Identifiability:
    s = problem.solver
    scales = np.array([q.scale for q in parameters])
    return analyse(
        [q.name for q in parameters],
        p * scales,
        scales,
        jac,
        residuals,
        s.rcond,
        s.max_relative_sd,
        s.strong_correlation,
    )


def identify(problem: Problem, executor: Executor, checkpoint: Path, progress: bool = True) -> Outcome:
    """Run every start, then the uncertainty and the before/after comparison, on ``executor``."""
    evaluator = Evaluator(problem, executor, checkpoint, progress)
    try:
        starts = [search(evaluator, p0) for p0 in starting_points(problem)]
        best = min(starts, key=lambda s: s.cost)
        low, high = problem.bounds()
        parameters = problem.parameters + [
            FitParameter(q.name, q.start, -np.inf, np.inf) for q in problem.check
        ]
        p = np.concatenate([best.p, [q.start / q.scale for q in problem.check]])
        bounds = (
            np.concatenate([low, np.full(len(problem.check), -np.inf)]),
            np.concatenate([high, np.full(len(problem.check), np.inf)]),
        )
        jac = jacobian(evaluator, p, problem.solver.diff_step, parameters, bounds, central=True)
        residuals = evaluator.batch([best.p])[0].residuals
        n = len(problem.parameters)
        fitted = _analyse(problem, problem.parameters, best.p, jac[:, :n], residuals)
        extended = _analyse(problem, parameters, p, jac, residuals) if problem.check else None
        tasks = evaluator.tasks(problem.values(problem.start_vector()), keep_series=True) + evaluator.tasks(
            problem.values(best.p), keep_series=True
        )
        detail: list[RecordingFit | None] = [None] * len(tasks)
        for i, fit in executor.map_unordered(evaluate, tasks):
            detail[i] = fit
    finally:
        evaluator.close()
    r = len(problem.recordings)
    return Outcome(
        problem,
        starts,
        best,
        fitted,
        extended,
        detail[:r],  # type: ignore[arg-type]
        detail[r:],  # type: ignore[arg-type]
        [e for s in starts for e in s.history],
        evaluator.resumed,
        evaluator.evaluated,
    )
