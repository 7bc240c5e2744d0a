"""Built-in and generated problems: random geometric teams with known true positions.

:func:`random_team` draws a team in 2-D or 3-D whose communication graph (all pairs within
R) has a prescribed average degree, and a connected base graph inside it (a random spanning
tree plus random further links up to the base degree); the remaining communication pairs
are the candidate links. :func:`ball_regions` gives every node a ball region that contains
its true position. The same seed always gives the same team.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.distance import pdist, squareform

from .errors import InvalidProblemError
from .geometry import Region
from .graph import diameter, hop_distances, is_connected
from .problem import Parameters, Problem
from .regions import EstimatorParameters, ReportTable, estimate_regions
from .trees import minimum_spanning_tree_mask

#: Estimator constants of the generated "paper regions" (R = 1): Theorem 1 gain, disturbance
#: bound and signal speed, with the paper's one-hop delay of 0.5 s.
PAPER_ESTIMATOR = EstimatorParameters(
    gain=1.0, disturbance_bound=0.15, signal_speed=2.4, communication_radius=1.0
)
PAPER_HOP_DELAY = 0.5

__all__ = [
    "Team",
    "ball_regions",
    "estimator_problem",
    "estimator_regions",
    "example_problem",
    "random_problem",
    "random_team",
]


@dataclass(frozen=True)
class Team:
    """A generated team: true positions (R = 1), base links and candidate links."""

    positions: NDArray[np.float64]
    links: NDArray[np.int64]
    candidate_links: NDArray[np.int64]
    central_node: int

    @property
    def n(self) -> int:
        """Number of robots.

        Examples
        --------
        >>> random_team(12, seed=3).n
        12
        """
        return len(self.positions)


def random_team(
    n: int,
    comm_degree: float = 8.0,
    base_degree: float = 6.0,
    dim: int = 3,
    seed: int = 0,
    max_tries: int = 200,
) -> Team:
    """A team whose communication graph is connected with average degree ``comm_degree``.

    Positions are uniform in a unit cube, then scaled so that the pair at the
    ``comm_degree * n / 2``-th smallest distance is exactly ``R = 1`` apart.

    Examples
    --------
    >>> team = random_team(30, seed=1)
    >>> team.n, round(2 * (len(team.links) + len(team.candidate_links)) / team.n)
    (30, 8)
    """
    if n < 1:
        raise InvalidProblemError("n", f"a team has at least one robot, got {n}")
    rng = np.random.default_rng(seed)
    n_comm = round(comm_degree * n / 2)
    n_base = round(base_degree * n / 2)
    for _ in range(max_tries):
        pos = rng.random((n, dim))
        d = pdist(pos)
        k = min(n_comm, len(d)) - 1
        radius = np.partition(d, k)[k]
        pos /= radius
        dist = squareform(d / radius)
        iu, ju = np.triu_indices(n, 1)
        within = dist[iu, ju] <= 1.0 + 1e-12
        comm = np.stack([iu[within], ju[within]], axis=1)
        if not is_connected(n, comm):
            continue
        # A random spanning tree: the MST of random weights.
        tree_mask = minimum_spanning_tree_mask(n, comm, rng.random(len(comm)) + 1.0)
        extra = rng.permutation(np.flatnonzero(~tree_mask))[: max(0, n_base - (n - 1))]
        base_mask = tree_mask.copy()
        base_mask[extra] = True
        links, cands = comm[base_mask], comm[~base_mask]
        ecc = hop_distances(n, links).max(axis=1)
        return Team(pos, links, cands, int(np.argmin(ecc)))
    raise InvalidProblemError(
        "comm_degree",
        f"no connected team of {n} nodes found in {max_tries} tries at degree {comm_degree:g}",
    )


def ball_regions(
    positions: NDArray[np.float64],
    min_radius: float = 0.02,
    max_radius: float = 0.15,
    seed: int = 0,
) -> list[Region]:
    """A ball per node, of random radius, containing the node's true position.

    Parameters
    ----------
    positions : ndarray of float, shape (n, dim)
        True positions.
    min_radius, max_radius : float
        Range of the uniform radii.
    seed : int
        Seed of the radii and of the offsets of the centres (uniform in each ball).

    Returns
    -------
    list of Region
        One ball per node.

    Examples
    --------
    >>> pos = random_team(10, seed=2).positions
    >>> all(bool(r.contains(p)) for r, p in zip(ball_regions(pos, seed=4), pos))
    True
    """
    rng = np.random.default_rng(seed)
    n, dim = positions.shape
    radii = np.asarray(min_radius + (max_radius - min_radius) * rng.random(size=(n,)))
    direction = rng.normal(size=(n, dim))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    offset = direction * (radii * rng.random(n) ** (1.0 / dim))[:, None]
    centres = positions + offset
    return [Region.ball(centres[i], float(radii[i])) for i in range(n)]


def estimator_regions(
    team: Team,
    estimator: EstimatorParameters = PAPER_ESTIMATOR,
    hop_delay: float = PAPER_HOP_DELAY,
    seed: int = 0,
    shrink: bool = False,
) -> list[Region]:
    """The central node's regions for a team, built from simulated delayed reports.

    A report about node i reaches the central node after one hop delay per hop of the
    shortest path; meanwhile the node drifted from its reported position by at most the
    Theorem 1 bound for that age, so the report is drawn uniformly in the ball of that
    radius around the true position. The estimator then builds the one-hop lenses and the
    multi-hop intersections, which contain every true position.

    Parameters
    ----------
    team : Team
        The team; its central node knows its own position exactly.
    estimator : EstimatorParameters
        Theorem 1 constants and signal speed (default: :data:`PAPER_ESTIMATOR`).
    hop_delay : float
        One-hop delay in seconds.
    seed : int
        Seed of the simulated report errors.
    shrink : bool
        Whether to tighten the regions by the kept links (:func:`estimate_regions`).

    Returns
    -------
    list of Region
        The region of every node, in node order.

    Examples
    --------
    >>> team = random_team(15, seed=1)
    >>> regs = estimator_regions(team, seed=2)
    >>> all(bool(r.contains(p)) for r, p in zip(regs, team.positions))
    True
    """
    rng = np.random.default_rng(seed)
    n, dim = team.positions.shape
    hops = hop_distances(n, team.links, sources=np.array([team.central_node]))[0]
    age = hops * hop_delay
    now = 1000.0
    drift = estimator.eps(age) * rng.random(n) ** (1.0 / dim)
    direction = rng.normal(size=(n, dim))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    reported = team.positions + direction * drift[:, None]
    table = ReportTable(team.central_node)
    for i in range(n):
        if i != team.central_node:
            table.record(i, reported[i], now - float(age[i]))
    return estimate_regions(
        team.central_node,
        team.positions[team.central_node],
        table,
        team.links,
        now,
        estimator,
        hop_delay,
        shrink=shrink,
        n_nodes=n,
    )


def estimator_problem(
    n: int,
    seed: int = 0,
    dim: int = 3,
    diameter_slack: int | None = 2,
    parameters: Parameters | None = None,
    shrink: bool = False,
) -> tuple[Problem, Team]:
    """Like :func:`random_problem`, with the paper's regions built by the estimator.

    Parameters
    ----------
    n, seed, dim, diameter_slack, parameters
        As for :func:`random_problem`.
    shrink : bool
        Whether the estimator tightens the regions by the kept links.

    Returns
    -------
    problem : Problem
        The problem, its regions from :func:`estimator_regions` (seed ``seed + 1``).
    team : Team
        The team it came from, with the true positions.

    Examples
    --------
    >>> pb, team = estimator_problem(12, seed=5)
    >>> len(pb.regions) == team.n == 12
    True
    """
    problem, team = random_problem(n, seed, dim, diameter_slack, parameters)
    regions = estimator_regions(team, seed=seed + 1, shrink=shrink)
    return replace(problem, regions=regions), team


def random_problem(
    n: int,
    seed: int = 0,
    dim: int = 3,
    diameter_slack: int | None = 2,
    parameters: Parameters | None = None,
    comm_degree: float = 8.0,
    base_degree: float = 6.0,
) -> tuple[Problem, Team]:
    """A random problem with ball regions, and the team it came from.

    Parameters
    ----------
    n : int
        Number of robots.
    seed : int
        Seed of the team (:func:`random_team`); the regions use ``seed + 1``.
    dim : int
        2 or 3.
    diameter_slack : int or None
        ``diameter_bound`` is the base graph's diameter plus ``diameter_slack``; when None,
        ``parameters.diameter_bound`` is kept.
    parameters : Parameters, optional
        Decision parameters (default: ``Parameters(cost_threshold=0.02)``).
    comm_degree, base_degree : float
        Average degrees of the communication graph and of the base graph.

    Returns
    -------
    problem : Problem
        Nodes ``0..n-1``, the team's links and candidate links, ball regions.
    team : Team
        The team, with the true positions.

    Examples
    --------
    >>> from solvers.graph import diameter, hop_distances
    >>> pb, team = random_problem(20, seed=1)
    >>> pb.parameters.diameter_bound == diameter(hop_distances(20, team.links)) + 2
    True
    """
    team = random_team(n, comm_degree, base_degree, dim=dim, seed=seed)
    par = parameters or Parameters(cost_threshold=0.02)
    if diameter_slack is not None:
        par = replace(par, diameter_bound=diameter(hop_distances(n, team.links)) + diameter_slack)
    problem = Problem(
        nodes=list(range(n)),
        links=[tuple(e) for e in team.links.tolist()],
        candidate_links=[tuple(e) for e in team.candidate_links.tolist()],
        central_node=team.central_node,
        regions=ball_regions(team.positions, seed=seed + 1),
        parameters=par,
    )
    return problem, team


def example_problem() -> Problem:
    """The built-in example: 20 robots in 3-D, ball regions, diameter bound 8.

    Returns
    -------
    Problem
        ``random_problem(20, seed=7)`` with ``diameter_bound=8`` and ``cost_threshold=0.02``.

    Examples
    --------
    >>> pb = example_problem()
    >>> len(pb.nodes), pb.parameters.diameter_bound
    (20, 8)
    """
    problem, _ = random_problem(
        20,
        seed=7,
        diameter_slack=None,
        parameters=Parameters(diameter_bound=8, cost_threshold=0.02),
    )
    return problem
