"""Events of the simulator's step, on both backends (the compiled kernel and numpy).

Small hand-placed teams check what a step does to the real and the central node's graph:
the diameter metric, breaks and their news, additions that cannot form, confirmations that
arrive after a break, against networkx hop distances.
"""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest
from numpy.typing import NDArray

from sim import SimConfig
from sim.engine import _advance, run
from sim.scenario import Scenario
from sim.state import DIRTY, Metrics, SimState, initial_state

BACKENDS = ("numba", "numpy")


def _world(
    points: list[list[float]], cfg: SimConfig, central: int = 0
) -> tuple[SimState, Scenario]:
    start = np.array(points, dtype=float)
    zero = np.zeros((1, 2))
    sc = Scenario(
        start, start.copy(), zero, zero, np.zeros(1), np.zeros(1)
    )  # no current, goals = start
    return initial_state(cfg, sc, central), sc


def _edges(adj: NDArray[np.bool_]) -> set[tuple[int, int]]:
    return {tuple(e) for e in np.argwhere(np.triu(adj)).tolist()}


SQUARE = [[0.0, 0.0], [8.0, 0.0], [8.0, 8.0], [0.0, 8.0]]  # links 01, 12, 23, 03


@pytest.mark.parametrize("backend", BACKENDS)
def test_diameter_metric_is_the_real_graphs_diameter_at_every_step(backend: str) -> None:
    # metrics.diameter[k] must be the hop diameter of the real graph of step k
    cfg = SimConfig(n_robots=12, steps=200, backend=backend)
    graphs = []
    res = run(cfg, "A", 0, observer=lambda k, s: graphs.append(_edges(s.real)))
    assert sum(d.deleted for d in res.decisions) > 0
    for k, edges in enumerate(graphs):
        g = nx.Graph(list(edges))
        g.add_nodes_from(range(cfg.n_robots))
        want = nx.diameter(g) if nx.is_connected(g) else -1
        assert res.metrics.diameter[k] == want, k


@pytest.mark.parametrize("backend", BACKENDS)
def test_news_of_a_break_takes_the_nearer_endpoints_hops(backend: str) -> None:
    # link (1, 2) of the square breaks at step 0; after the break robot 1 is 1 hop
    # from the central node 0 and robot 2 is 2 hops (via 3): the news arrives at
    # 0 + 1 + h * min(1, 2) (networkx on the graph after the break).
    cfg = SimConfig(n_robots=4, backend=backend)
    s, sc = _world(SQUARE, cfg)
    s.pos[2] = [5.0, 10.5]  # 10.9 m from robot 1 (> R), 5.6 m from robot 3
    m = Metrics.empty(30)
    g = nx.Graph([(0, 1), (2, 3), (0, 3)])
    due = (
        0
        + 1
        + cfg.hop_steps * min(nx.shortest_path_length(g, 0, 1), nx.shortest_path_length(g, 0, 2))
    )
    _advance(cfg, s, sc, 0, 1, m)
    assert m.broken_links[0] == 1 and not s.real[1, 2]
    _advance(cfg, s, sc, 1, due - 1, m)
    assert s.central[1, 2], "the central node cannot know yet"
    _advance(cfg, s, sc, due - 1, due, m)
    assert not s.central[1, 2], "the news has arrived"


@pytest.mark.parametrize("backend", BACKENDS)
def test_two_links_breaking_in_one_step_count_as_two(backend: str) -> None:
    # broken_links[k] is the number of links that broke at step k
    cfg = SimConfig(n_robots=4, backend=backend)
    s, sc = _world(SQUARE, cfg)
    s.pos[2] = [12.0, 12.0]  # 12.6 m from robot 1 and from robot 3: both links break
    m = Metrics.empty(1)
    _advance(cfg, s, sc, 0, 1, m)
    assert _edges(s.real) == {(0, 1), (0, 3)}
    assert m.broken_links[0] == 2


@pytest.mark.parametrize("backend", BACKENDS)
def test_an_addition_whose_references_are_beyond_the_planning_radius_does_not_form(
    backend: str,
) -> None:
    # "an addition forms if the two robots are within R and their references within L"
    cfg = SimConfig(n_robots=4, backend=backend)
    s, sc = _world(SQUARE, cfg)
    assert not s.real[0, 2]
    s.pos[2] = [6.5, 6.5]  # true positions 9.2 m apart (<= R) but references 11.3 m (> L = 9 m)
    s.add_at[0, 2] = 1
    s.confirm_delay[0, 2] = 5
    m = Metrics.empty(1)
    _advance(cfg, s, sc, 0, 1, m)
    assert not s.real[0, 2] and not s.confirm_ok[0, 2]


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_link_that_broke_before_its_confirmation_never_enters_the_central_graph(
    backend: str,
) -> None:
    # (0, 2) formed (confirmation due at step 20) then broke at step 0; the news of the
    # break reaches the central node 0 first (step 1); the late confirmation must not
    # make the central node believe in a missing link.
    cfg = SimConfig(n_robots=4, backend=backend)
    s, sc = _world(SQUARE, cfg)
    s.real[0, 2] = s.real[2, 0] = True
    s.confirm_ok[0, 2] = True
    s.confirm_at[0, 2] = 20
    s.flags[DIRTY] = 1  # the diameter changed
    s.pos[2] = [9.0, 9.0]  # 12.7 m from robot 0: breaks at once; 1-2 and 2-3 stay <= R
    m = Metrics.empty(30)
    _advance(cfg, s, sc, 0, 25, m)
    assert not s.real[0, 2]
    assert m.broken_links[0] == 1
    assert not s.central[0, 2]
    assert _edges(s.central) <= _edges(s.real)


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_link_that_broke_has_no_deletion_left_in_flight(backend: str) -> None:
    # a deletion order in flight for a link that breaks is void: the pair is free again
    cfg = SimConfig(n_robots=4, backend=backend)
    s, sc = _world(SQUARE, cfg)
    s.central[1, 2] = s.central[2, 1] = False  # the central node ordered (1, 2) deleted ...
    s.delete_at[1, 2] = 40  # ... the order arrives at step 40
    s.pos[2] = [5.0, 10.5]  # but the link breaks at step 0
    m = Metrics.empty(1)
    _advance(cfg, s, sc, 0, 1, m)
    assert not s.real[1, 2]
    assert not s.pending()[1, 2]
