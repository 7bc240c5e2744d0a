"""Interchange with networkx: a problem as a graph and back.

Every node carries its region in the ``region`` attribute and every edge a ``kind``
attribute, ``"base"`` or ``"candidate"``; the central node and the parameters are graph
attributes.
"""

from __future__ import annotations

import networkx as nx

from .errors import InvalidProblemError
from .problem import Node, Parameters, Problem

__all__ = ["from_networkx", "to_networkx"]


def to_networkx(problem: Problem) -> nx.Graph:
    """The problem as a graph: node attribute ``region``, edge attribute ``kind``.

    Parameters
    ----------
    problem : Problem
        The problem to convert.

    Returns
    -------
    networkx.Graph
        One node per problem node (attribute ``region``), one edge per base link
        (``kind="base"``) and per candidate link (``kind="candidate"``; a candidate that is
        also a base link is a base edge); graph attributes ``central_node`` and
        ``parameters``.

    Examples
    --------
    >>> from solvers.geometry import Region
    >>> pb = Problem(nodes=[0, 1, 2], links=[(0, 1), (1, 2)], candidate_links=[(0, 2)],
    ...              central_node=1,
    ...              regions=[Region.ball([x, 0.0], 0.05) for x in (0.0, 0.5, 0.9)])
    >>> g = to_networkx(pb)
    >>> sorted(g.edges(data="kind")), g.graph["central_node"], g.nodes[2]["region"].kind
    ([(0, 1, 'base'), (0, 2, 'candidate'), (1, 2, 'base')], 1, 'ball')
    >>> import networkx as nx
    >>> nx.diameter(g.edge_subgraph(pb.links))
    2
    """
    g = nx.Graph(central_node=problem.central_node, parameters=problem.parameters)
    for v, region in zip(problem.nodes, problem.regions, strict=True):
        g.add_node(v, region=region)
    g.add_edges_from(problem.candidate_links, kind="candidate")
    g.add_edges_from(problem.links, kind="base")
    return g


def from_networkx(
    graph: nx.Graph, central_node: Node | None = None, parameters: Parameters | None = None
) -> Problem:
    """Inverse of :func:`to_networkx`; graph attributes fill what is not given.

    Parameters
    ----------
    graph : networkx.Graph
        Every node with a ``region`` attribute; edges of ``kind`` ``"base"`` (the default
        for an edge without one) or ``"candidate"`` (other kinds are dropped).
    central_node : node, optional
        Default: the graph attribute ``central_node``.
    parameters : Parameters, optional
        Default: the graph attribute ``parameters``, else :class:`Parameters` ().

    Returns
    -------
    Problem
        Nodes in the graph's node order; not validated.

    Raises
    ------
    InvalidProblemError
        When a node has no ``region`` attribute (field ``regions``).

    Examples
    --------
    >>> from solvers.geometry import Region
    >>> pb = Problem(nodes=[0, 1, 2], links=[(0, 1), (1, 2)], candidate_links=[(0, 2)],
    ...              central_node=1,
    ...              regions=[Region.ball([x, 0.0], 0.05) for x in (0.0, 0.5, 0.9)])
    >>> g = to_networkx(pb)
    >>> g.add_edge(0, 2, kind="base")  # promote the candidate to a base link
    >>> back = from_networkx(g)
    >>> sorted(back.links), back.candidate_links, back.central_node
    ([(0, 1), (0, 2), (1, 2)], (), 1)
    >>> import networkx as nx
    >>> from_networkx(nx.path_graph(2), central_node=0)
    Traceback (most recent call last):
    ...
    solvers.errors.InvalidProblemError: regions: node 0 has no 'region' attribute
    """
    nodes = list(graph.nodes)
    missing = [v for v in nodes if "region" not in graph.nodes[v]]
    if missing:
        raise InvalidProblemError("regions", f"node {missing[0]!r} has no 'region' attribute")
    base = [(u, v) for u, v, k in graph.edges(data="kind", default="base") if k == "base"]
    cand = [(u, v) for u, v, k in graph.edges(data="kind", default="base") if k == "candidate"]
    return Problem(
        nodes=nodes,
        links=base,
        candidate_links=cand,
        central_node=graph.graph.get("central_node") if central_node is None else central_node,
        regions=[graph.nodes[v]["region"] for v in nodes],
        parameters=parameters or graph.graph.get("parameters") or Parameters(),
    )
