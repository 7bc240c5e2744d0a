"""The simulator's protocol: orders, hand-over, candidates, regions and the first central node.

Each test checks a documented contract against an independent computation (networkx hop
distances, a recomputation without information the central node does not have).
"""

from __future__ import annotations

import dataclasses
from typing import Any

import networkx as nx
import numpy as np
from numpy.typing import NDArray

from sim import SimConfig, dynamics
from sim.engine import run
from sim.orders import apply_delayed
from sim.protocol import build_problem, central_regions, predicted_positions
from sim.scenario import Scenario, draw_scenario, pairs_within
from sim.state import (
    CENTRAL,
    HANDOVER_AT,
    HANDOVER_TO,
    Metrics,
    SimState,
    constants,
    initial_state,
)


def _square_state(cfg: SimConfig, central: int = 0) -> tuple[SimState, Scenario]:
    """Four robots on a square of side 8 m: links 01, 12, 23, 03 (diagonals 11.3 m > 9 m)."""
    start = np.array([[0.0, 0.0], [8.0, 0.0], [8.0, 8.0], [0.0, 8.0]])
    zero = np.zeros((1, 2))
    sc = Scenario(start, start.copy(), zero, zero, np.zeros(1), np.zeros(1))
    s = initial_state(cfg, sc, central)
    assert {tuple(e) for e in np.argwhere(np.triu(s.real)).tolist()} == {
        (0, 1),
        (1, 2),
        (2, 3),
        (0, 3),
    }
    return s, sc


def _nx_hops(adj: NDArray[np.bool_]) -> dict[int, dict[int, int]]:
    g = nx.Graph([tuple(e) for e in np.argwhere(np.triu(adj)).tolist()])
    g.add_nodes_from(range(len(adj)))
    return dict(nx.all_pairs_shortest_path_length(g))


def test_a_new_decision_cancels_a_handover_still_travelling() -> None:
    # "This decision replaces any handover still travelling from an earlier one."
    cfg = SimConfig(n_robots=4)
    s = initial_state(cfg, draw_scenario(cfg, 0), 3)
    apply_delayed(s, {"deleted_links": [], "added_links": [], "central_node": 0}, 40, cfg)
    assert (int(s.flags[HANDOVER_AT]), int(s.flags[HANDOVER_TO])) == (45, 0)
    apply_delayed(s, {"deleted_links": [], "added_links": [], "central_node": 3}, 42, cfg)
    assert int(s.flags[HANDOVER_AT]) == -1 and int(s.flags[HANDOVER_TO]) == -1


def test_pairs_with_an_order_or_confirmation_in_flight_are_not_candidates() -> None:
    # build_problem's candidates exclude pairs "with no order or confirmation in flight"
    cfg = SimConfig(n_robots=4)
    s = initial_state(cfg, draw_scenario(cfg, 0), 3)
    s.central[0, 1] = s.central[1, 0] = False
    now = 0.0

    def cands() -> tuple[tuple[Any, Any], ...]:
        pb = build_problem(
            s, cfg, central_regions(s, cfg, now), predicted_positions(s, cfg, now), False
        )
        return pb.candidate_links

    assert cands() == ((0, 1),)  # the free pair is a candidate ...
    for field in ("add_at", "confirm_at", "delete_at"):
        t = s.copy()
        getattr(t, field)[0, 1] = 57  # ... but not while anything about it is in flight
        assert t.pending()[0, 1] and t.pending()[1, 0], field
        pb = build_problem(
            t, cfg, central_regions(t, cfg, now), predicted_positions(t, cfg, now), False
        )
        assert pb.candidate_links == (), field


def test_orders_travel_over_the_real_graph_not_the_central_nodes_belief() -> None:
    # the central node dropped (0, 3) from its graph at once (deletion ordered earlier),
    # the real link is still there until the order arrives: new orders still use it.
    cfg = SimConfig(n_robots=4)
    s, _ = _square_state(cfg, central=0)
    s.central[0, 3] = s.central[3, 0] = False
    s.delete_at[0, 3] = 100
    hops = _nx_hops(s.real)  # the real graph
    k, h = 40, cfg.hop_steps
    apply_delayed(s, {"deleted_links": [[2, 3]], "added_links": [], "central_node": 3}, k, cfg)
    assert int(s.delete_at[2, 3]) == k + h * max(hops[0][2], hops[0][3])  # 2 hops, not 3
    assert int(s.flags[HANDOVER_AT]) == k + h * hops[0][3]  # 1 hop, not 3


def test_central_regions_use_only_what_the_central_node_knows() -> None:
    # a real link the central node does not know of (here (0, 3), whose deletion it
    # ordered) must not change its estimate; nor may the estimate ignore a link it believes in.
    cfg = SimConfig(n_robots=4)
    s, _ = _square_state(cfg, central=0)
    s.central[0, 3] = s.central[3, 0] = False
    with_link = central_regions(s, cfg, now=0.0)
    t = s.copy()
    t.real[0, 3] = t.real[3, 0] = False
    without = central_regions(t, cfg, now=0.0)
    for a, b in zip(with_link, without, strict=True):
        np.testing.assert_array_equal(a.radii, b.radii)
        np.testing.assert_array_equal(a.centres, b.centres)


def test_the_central_nodes_own_prediction_is_its_true_position() -> None:
    # "The central node's own entry is exact." (between communication rounds too)
    cfg = SimConfig(n_robots=6)
    sc = draw_scenario(cfg, 1)
    s = initial_state(cfg, sc, 2)
    floats, ints = constants(cfg)
    dynamics.advance(s, sc, floats, ints, 0, 3, Metrics.empty(3))  # 3 steps: no round yet
    phat = predicted_positions(s, cfg, now=3 * cfg.dt)
    np.testing.assert_array_equal(phat[2], s.pos[2])


def test_first_central_node_is_the_centre_of_the_initial_real_graph() -> None:
    # the first central node is the least-eccentric node (lowest index on ties) of the
    # initial base graph (all pairs within the planning radius), computed here with networkx.
    cfg = SimConfig(n_robots=12, steps=1)
    for seed in (0, 2, 5):
        seen: list[int] = []

        def observe(k: int, st: SimState, seen: list[int] = seen) -> None:
            seen.append(int(st.flags[CENTRAL]))

        run(cfg, "D", seed, observer=observe)
        sc = draw_scenario(cfg, seed)
        g = nx.Graph(
            [
                tuple(e)
                for e in np.argwhere(np.triu(pairs_within(sc.start, cfg.plan_radius))).tolist()
            ]
        )
        ecc = nx.eccentricity(g)
        best = min(ecc.values())
        assert seen[0] == min(v for v, e in ecc.items() if e == best), seed


def test_reuse_key_names_the_central_node() -> None:
    # _point_key's docstring says the key is "links, central node,
    # which links are stressed"; two problems differing only in the central node must not
    # share a key (C's BFS fallback is rooted at the central node).
    from sim.engine import _point_key
    from sim.protocol import build_problem, true_regions
    from sim.scenario import draw_scenario
    from sim.state import initial_state

    cfg = SimConfig(n_robots=6)
    s = initial_state(cfg, draw_scenario(cfg, 0), 0)
    pb = build_problem(s, cfg, true_regions(s), s.pos.copy(), idealised=True)
    other = dataclasses.replace(pb, central_node=1)
    k0, k1 = _point_key(s, pb, cfg), _point_key(s, other, cfg)
    assert k0 is not None and k1 is not None and k0 != k1
