"""How the central node's orders reach the team.

Delayed methods (A, D, milp, relaxation) send their orders one hop delay per hop over the
real graph:

- a deletion leaves the central node's graph at once and the real graph when the order has
  reached both robots;
- an addition is attempted when the order has reached both robots (it forms if they are
  within ``R`` and their references within the planning radius, so that the new link can
  be kept); its outcome reaches the decision's new central node one hop delay per hop
  later, and only then does the link enter the central node's graph;
- the new central node takes over when the decision, which names it, reaches it.

The idealised baselines B and C have every order take effect at once.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from solvers.graph import UNREACHABLE, hop_distances

from .config import SimConfig
from .protocol import reachable
from .state import CENTRAL, DIRTY, HANDOVER_AT, HANDOVER_TO, SimState

__all__ = ["apply_delayed", "apply_immediate"]


def _pairs(raw: Any) -> list[tuple[int, int]]:
    return [(min(int(a), int(b)), max(int(a), int(b))) for a, b in raw]


def apply_delayed(state: SimState, decision: dict[str, Any], k: int, config: SimConfig) -> None:
    """Schedule a delayed method's orders (see the module docstring).

    Parameters
    ----------
    state : SimState
        Updated in place: the central node's graph, the scheduled deletions, additions
        and confirmations, and the handover.
    decision : dict
        In :func:`solvers.interchange.decision_to_dict` form; ``deleted_links``,
        ``added_links`` and ``central_node`` are read.
    k : int
        The step of the decision.
    config : SimConfig
        Team size and the hop delay in steps.

    Examples
    --------
    The central node 3 orders the deletion of link (0, 1), whose far end is two hops
    away, and hands over to robot 0, one hop away (one hop delay is 5 steps):

    >>> from sim.scenario import draw_scenario
    >>> from sim.state import initial_state
    >>> cfg = SimConfig(n_robots=4)
    >>> s = initial_state(cfg, draw_scenario(cfg, 0), 3)
    >>> decision = {"deleted_links": [[0, 1]], "added_links": [], "central_node": 0}
    >>> apply_delayed(s, decision, 40, cfg)
    >>> bool(s.central[0, 1]), bool(s.real[0, 1]), int(s.delete_at[0, 1])
    (False, True, 50)
    >>> from sim.state import HANDOVER_AT, HANDOVER_TO
    >>> int(s.flags[HANDOVER_AT]), int(s.flags[HANDOVER_TO])
    (45, 0)
    """
    c = int(state.flags[CENTRAL])
    hops = hop_distances(config.n_robots, np.argwhere(np.triu(state.real)).astype(np.int64)).astype(
        np.int64
    )
    hops[hops >= UNREACHABLE] = -1
    h = config.hop_steps
    new_central = int(decision["central_node"])
    for i, j in _pairs(decision["deleted_links"]):
        state.central[i, j] = state.central[j, i] = False
        if state.real[i, j] and hops[c, i] >= 0 and hops[c, j] >= 0:
            state.delete_at[i, j] = k + h * max(hops[c, i], hops[c, j])
    for i, j in _pairs(decision["added_links"]):
        if hops[c, i] < 0 or hops[c, j] < 0:
            continue
        back = [x for x in (hops[i, new_central], hops[j, new_central]) if x >= 0]
        state.add_at[i, j] = k + h * max(hops[c, i], hops[c, j])
        state.confirm_delay[i, j] = h * min(back) if back else 1 << 40
    # This decision replaces any handover still travelling from an earlier one.
    state.flags[HANDOVER_AT] = state.flags[HANDOVER_TO] = -1
    if new_central != c and hops[c, new_central] >= 0:
        state.flags[HANDOVER_AT] = k + h * hops[c, new_central]
        state.flags[HANDOVER_TO] = new_central


def apply_immediate(state: SimState, decision: dict[str, Any], config: SimConfig) -> None:
    """Apply an idealised method's orders at once: the real graph becomes the posed links
    (the communication graph) minus the deletions, plus any additions.

    Parameters
    ----------
    state : SimState
        Updated in place: the real graph, the central node's graph (the same) and the
        central node.
    decision : dict
        In :func:`solvers.interchange.decision_to_dict` form; ``deleted_links``,
        ``added_links`` and ``central_node`` are read.
    config : SimConfig
        ``R`` and the planning radius (see :func:`reachable`).

    Examples
    --------
    >>> from sim.scenario import draw_scenario
    >>> from sim.state import initial_state
    >>> cfg = SimConfig(n_robots=4)
    >>> s = initial_state(cfg, draw_scenario(cfg, 0), 3)
    >>> np.argwhere(np.triu(s.real)).tolist()
    [[0, 1], [0, 2], [0, 3], [1, 2]]
    >>> decision = {"deleted_links": [[0, 1], [1, 2]], "added_links": [], "central_node": 0}
    >>> apply_immediate(s, decision, cfg)
    >>> np.argwhere(np.triu(s.real)).tolist(), int(s.flags[CENTRAL])
    ([[0, 2], [0, 3]], 0)
    """
    near = reachable(state, config)
    graph = state.real | near
    for i, j in _pairs(decision["deleted_links"]):
        graph[i, j] = graph[j, i] = False
    for i, j in _pairs(decision["added_links"]):
        graph[i, j] = graph[j, i] = bool(near[i, j])
    state.real[:] = graph
    state.central[:] = state.real
    state.flags[CENTRAL] = int(decision["central_node"])
    state.flags[HANDOVER_AT] = -1
    state.flags[DIRTY] = 1
