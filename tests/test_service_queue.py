"""A request that waits in line for a solver still answers within its hard deadline."""

from __future__ import annotations

import json
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor

import httpx
import pytest

from solvers import Parameters
from solvers.examples import random_problem
from solvers.interchange import problem_to_dict
from tests.live_server import running_server

TIME_LIMIT = 1.5


@pytest.fixture(scope="module")
def one_slot_server() -> Iterator[str]:
    # one solver, a waiting line, the default deadline margin (1 s)
    with running_server({"TOPOCTL_POOL_SIZE": "1", "TOPOCTL_MAX_QUEUE": "4"}) as url:
        yield url


def test_a_queued_request_gets_the_time_left_not_a_deadline_kill(one_slot_server: str) -> None:
    par = Parameters(diameter_bound=8, cost_threshold=0.02)
    problem = problem_to_dict(random_problem(50, seed=0, diameter_slack=None, parameters=par)[0])
    # the general N = 50 model is not closed in 1.5 s: the first call uses its whole limit
    request = {"problem": problem, "method": "milp", "options": {"time_limit": TIME_LIMIT}}
    body = json.dumps(request)

    def post(_: int) -> httpx.Response:
        return httpx.post(
            f"{one_slot_server}/v1/decisions",
            content=body,
            headers={"content-type": "application/json"},
            timeout=30.0,
        )

    with ThreadPoolExecutor(2) as pool:
        answers = [r.json() for r in pool.map(post, range(2))]
    for a in answers:
        # a second call served its full limit after waiting would overrun limit + margin
        # and come back NO_SOLUTION_FOUND "the hard deadline ... passed"
        assert "hard deadline" not in a["message"], a["message"]
        assert a["status"] in ("FEASIBLE", "OPTIMAL")
        assert a["deleted_links"]
