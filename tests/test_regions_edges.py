"""Position estimation and geometry at their edges: what a mutation run found unpinned.

A mutation run over the estimator, the ball sets, the report tree, the geometry and the
interchange (56 mutants, 24 survived, 23 of them real gaps) showed that an unsound Theorem 1
bound (0.9 d_M), a wrong non-emptiness witness, a deep node losing its own ball, a wrong
delay per link, ignored shrink rounds, an empty three-ball region accepted, and lossy or lax
interchange all passed the suite. References are exact: Theorem 1's eps written out,
hand-computed geometry, or an independent code path.
"""

from __future__ import annotations

import json
import math
from dataclasses import fields, replace

import numpy as np
import pytest

from solvers.ballsets import shrink_regions
from solvers.decide import decide
from solvers.errors import InvalidProblemError
from solvers.geometry import Region, pack_regions
from solvers.interchange import decision_to_dict, problem_from_dict
from solvers.region_interchange import point_from_dict, region_from_dict, region_to_dict
from solvers.regions import estimate_regions, multi_hop_regions, one_hop_region
from solvers.report_paths import shortest_path_tree
from solvers.reports import EstimatorParameters, Report, ReportTable
from tests.region_sets import same_set, triangle


def theorem1_eps(dt: float, gain: float, d_m: float) -> float:
    """The proof's eps(dt), written out (READING.md, "Error bound")."""
    return math.sqrt(2.0 * (1.0 - math.exp(-(gain - 0.5) * dt)) / (2.0 * gain - 1.0)) * d_m


def inside_ball(
    region: Region, centre: np.ndarray, radius: float, rng: np.random.Generator
) -> bool:
    """Whether sampled points of ``region`` all lie in B(centre, radius) (rejection sampling)."""
    k = int(np.argmin(region.radii))
    c, r = region.centres[k], float(region.radii[k])
    pts = c + rng.uniform(-r, r, size=(20000, region.dim))
    pts = pts[region.contains(pts, tol=0.0)]
    assert len(pts) > 100
    return bool(np.all(np.linalg.norm(pts - centre, axis=1) <= radius * (1 + 1e-9)))


# --- estimator constants ----------------------------------------------------------------------


def test_eps_is_theorem_1s_bound_with_gain_and_disturbance_in_place() -> None:
    params = EstimatorParameters(1.7, 0.35, 2.0, 1.0)
    for dt in (0.0, 0.1, 1.0, 7.5):
        assert float(params.eps(dt)) == pytest.approx(theorem1_eps(dt, 1.7, 0.35), rel=1e-12)
    reg = one_hop_region([0.0, 0.0], Report([0.3, 0.0], 1.0), 1.4, params)
    assert reg.radii[1] == pytest.approx(theorem1_eps(0.4, 1.7, 0.35), rel=1e-12)


# --- one-hop and multi-hop input handling --------------------------------------------------------


def test_a_report_stamped_now_is_valid() -> None:
    params = EstimatorParameters(1.0, 0.1, 4.0, 1.0)
    reg = one_hop_region([0.0, 0.0], Report([0.0, 0.0], 2.0), 2.0, params)
    assert reg.contains([0.0, 0.0]) and np.all(reg.radii == 0.0)
    tab = ReportTable(0, {1: Report([0.5, 0.0], 2.0)})
    regs = estimate_regions(0, [0.0, 0.0], tab, [[0, 1]], 2.0, params, 0.5)
    assert regs[1].contains([0.5, 0.0])


def test_one_hop_near_tangent_balls_keep_the_hop_ball() -> None:
    # the one-hop equation must certify what estimate_regions certifies (relative 1e-10)
    params = EstimatorParameters(1.0, 0.3, 1e4, 2.0)
    eps = theorem1_eps(0.5, 1.0, 0.3)
    rep = Report([2.0 + eps + 5e-11 * (3.0 + eps), 0.0], -0.5)
    reg = one_hop_region([0.0, 0.0], rep, 0.0, params, kept_link=True, on_inconsistent="raise")
    assert reg.n_balls == 2
    reg.validate()


def test_multi_hop_refuses_a_future_report_and_a_parent_for_the_root() -> None:
    params = EstimatorParameters(1.0, 0.1, 1.0, 10.0)
    base = dict(
        central_node=0,
        positions=[[0.0, 0.0], [1.0, 0.0]],
        timestamps=[0.0, 1.0],
        parents=[-1, 0],
        hop_delays=[0.0, 0.5],
        now=2.0,
        params=params,
    )
    for change, field in (
        ({"timestamps": [0.0, 3.0]}, "timestamps"),
        ({"parents": [1, 0]}, "parents"),
    ):
        with pytest.raises(InvalidProblemError) as info:
            multi_hop_regions(**{**base, **change})  # type: ignore[arg-type]
        assert info.value.field == field


# --- emptiness certification along the tree ------------------------------------------------------

P_CHAIN = EstimatorParameters(1.0, 0.1, 4.0, 1.0)  # v dt = 2 capped at R = 1; eps(0.5) ~ 0.066


def chain_regions(xs: list[float], offset: float = 0.0) -> tuple[list[Region], list[int]]:
    tab = ReportTable(0)
    for node, x in enumerate(xs, start=1):
        tab.record(node, [offset + x, 0.0], 9.5)
    links = [[i, i + 1] for i in range(len(xs))]
    found: list[int] = []
    regs = estimate_regions(0, [offset, 0.0], tab, links, 10.0, P_CHAIN, 0.5, inconsistent=found)
    return regs, found


@pytest.mark.parametrize(
    ("xs", "offset", "flagged"),
    [
        # node 2 is 1.8 from node 1 over a kept link of R = 1 (+ 2 eps ~ 0.13): empty
        ([0.9, -0.9], 0.0, [2]),
        # node 2 contradicts its path and falls back to its own ball at 6.8; node 3 is 5.2 from
        # that ball: empty too
        ([0.9, 6.8, 1.6], 0.0, [2, 3]),
        # node 2 is 1.1 from node 1 (> 1 + eps_2, < 1 + eps_1 + eps_2): non-empty, found by the
        # convex test; node 3 is 50 away from node 2's ball: empty
        ([0.9, 2.0, -48.5], 50.0, [3]),
    ],
)
def test_a_region_not_flagged_is_never_empty(
    xs: list[float], offset: float, flagged: list[int]
) -> None:
    regs, found = chain_regions(xs, offset)
    assert found == flagged
    for i, reg in enumerate(regs):
        reg.validate(f"regions[{i}]")  # every returned region is a non-empty set


def test_deep_nodes_keep_their_theorem_1_ball() -> None:
    """Capping a deep path at 16 balls may drop hop balls, never the node's own ball."""
    rng = np.random.default_rng(5)
    n = 30
    params = EstimatorParameters(1.0, 1.0, 2.0, 1.0)
    truth = np.stack([0.99 * np.arange(n), np.zeros(n)], 1)
    tab = ReportTable(0)
    for i in range(1, n):
        tab.record(i, truth[i], 100.0 - 0.5 * i)
    links = np.stack([np.arange(n - 1), np.arange(1, n)], 1)
    regs = estimate_regions(0, truth[0], tab, links, 100.0, params, 0.5)
    for i in range(17, n):
        eps = theorem1_eps(0.5 * i, 1.0, 1.0)
        assert inside_ball(regs[i], truth[i], eps, rng), i


# --- the report tree and its delays ------------------------------------------------------------


def test_tree_parents_are_one_level_up_not_a_lower_index_sibling() -> None:
    links = np.array([[0, 1], [1, 2], [0, 5], [5, 4], [2, 4], [0, 3]])
    parents, depth = shortest_path_tree(0, links, 6)
    assert parents.tolist() == [-1, 0, 1, 0, 5, 0]
    child = parents >= 0
    assert np.all(depth[parents[child]] == depth[child] - 1)


def test_per_link_delays_follow_the_order_of_the_links() -> None:
    params = EstimatorParameters(1.0, 2.0, 1.0, 10.0)  # no capping: r = v * delay; big eps
    tab = ReportTable(0, {i: Report([0.5 * i, 0.0], 9.0) for i in (1, 2, 3)})
    links = [[2, 3], [0, 1], [1, 2]]
    by_array = estimate_regions(0, [0.0, 0.0], tab, links, 10.0, params, [0.3, 0.9, 0.2])
    by_map = estimate_regions(
        0, [0.0, 0.0], tab, links, 10.0, params, {(2, 3): 0.3, (0, 1): 0.9, (1, 2): 0.2}
    )
    rng = np.random.default_rng(0)
    for a, b in zip(by_array, by_map, strict=True):
        assert same_set(a, b, rng)
    paper = multi_hop_regions(
        0,
        [[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.5, 0.0]],
        [10.0, 9.0, 9.0, 9.0],
        [-1, 0, 1, 2],
        [0.0, 0.0, 0.2, 0.3],
        10.0,
        params,
    )
    for a, b in zip(by_array, paper, strict=True):
        assert same_set(a, b, rng)


def test_a_zero_delay_error_names_a_link_given_child_first() -> None:
    tab = ReportTable(0, {1: Report([1.0, 0.0], 1.0), 2: Report([2.0, 0.0], 0.5)})
    with pytest.raises(InvalidProblemError) as info:
        estimate_regions(
            0,
            [0.0, 0.0],
            tab,
            [[1, 0], [2, 1]],
            2.0,
            EstimatorParameters(1.0, 0.2, 2.0, 1.0),
            [0.5, 0.0],
        )
    assert info.value.field == "hop_delay[1]"


def test_a_delay_given_both_ways_round_uses_the_larger() -> None:
    params = EstimatorParameters(1.0, 2.0, 1.0, 10.0)  # eps(1) = 1.78: the hop balls cut
    tab = ReportTable(0, {1: Report([0.5, 0.0], 9.0), 2: Report([1.0, 0.0], 9.0)})
    links = [[0, 1], [1, 2]]
    both = estimate_regions(
        0, [0.0, 0.0], tab, links, 10.0, params, {(0, 1): 0.5, (1, 2): 0.2, (2, 1): 0.7}
    )
    larger = estimate_regions(0, [0.0, 0.0], tab, links, 10.0, params, {(0, 1): 0.5, (1, 2): 0.7})
    rng = np.random.default_rng(1)
    assert same_set(both[2], larger[2], rng)
    assert not same_set(
        both[2],
        estimate_regions(0, [0.0, 0.0], tab, links, 10.0, params, {(0, 1): 0.5, (1, 2): 0.2})[2],
        rng,
    )


# --- link shrinking rounds ---------------------------------------------------------------------


def test_shrink_rounds_propagate_along_a_chain() -> None:
    regs = [
        Region.ball([0.0, 0.0], 0.1),
        Region.ball([1.0, 0.0], 1.5),
        Region.ball([2.0, 0.0], 2.0),
    ]
    links = [[0, 1], [1, 2]]
    one = shrink_regions(regs, links, R=1.0, rounds=1)
    two = shrink_regions(regs, links, R=1.0, rounds=2)
    # |p2| <= |p1| + 1 <= |p0| + 2 <= 2.1: the second round brings node 0's bound to node 2
    assert one[2].contains([3.0, 0.0]) and not two[2].contains([3.0, 0.0])
    assert two[2].contains([2.09, 0.0])
    again = shrink_regions(one, links, R=1.0, rounds=1)
    assert same_set(again[2], two[2], np.random.default_rng(2))


def test_estimate_regions_applies_every_shrink_round() -> None:
    params = EstimatorParameters(1.0, 2.0, 1.8, 1.0)
    tab = ReportTable(0)
    tab.record(1, [0.9, 0.0], 6.0)
    tab.record(2, [1.8, 0.0], 6.0)
    tab.record(3, [2.7, 0.0], 9.99)  # fresh: a tight ball that shrinking carries back
    tab.record(4, [0.9, 0.9], 6.0)
    links = [[0, 1], [1, 2], [2, 3], [0, 4], [4, 3]]
    plain = estimate_regions(0, [0.0, 0.0], tab, links, 10.0, params, 0.5)
    want = plain
    for rounds in (1, 2, 3):
        want = shrink_regions(want, links, 1.0, 1)
        got = estimate_regions(
            0, [0.0, 0.0], tab, links, 10.0, params, 0.5, shrink=True, shrink_rounds=rounds
        )
        rng = np.random.default_rng(rounds)
        assert all(same_set(a, b, rng) for a, b in zip(got, want, strict=True)), rounds


# --- geometry ------------------------------------------------------------------------------------


@pytest.mark.parametrize("dim", [2, 3])
def test_validate_refuses_three_balls_meeting_pairwise_but_not_all(dim: int) -> None:
    # side 1.9 < 2 r: every pair meets; circumradius 1.9 / sqrt(3) = 1.097 > r: no common point
    centres, radii = triangle(dim, 1.9, 1.0)
    with pytest.raises(InvalidProblemError, match="empty intersection"):
        Region(centres, radii).validate()
    Region(*triangle(dim, 1.7, 1.0)).validate()  # circumradius 0.98 < 1: a common point


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("overlap", [3e-4, 1e-6])
def test_validate_takes_a_thin_lens_cut_by_a_third_ball(dim: int, overlap: float) -> None:
    # the origin lies inside all three balls, yet the cyclic projections crawled between the
    # nearly tangent pair and the region was refused as empty (a reviewer, from 3e-4 down)
    a = 0.3
    centres = np.array([[-a + overlap / 2, 0, 0], [a - overlap / 2, 0, 0], [0, 0.05, 0]])
    radii = np.array([a, a, 0.07])
    centres = centres[:, :dim]
    assert np.all(np.linalg.norm(centres, axis=1) < radii)  # the origin is inside each
    Region(centres, radii).validate()
    # moved apart by as much again the pair no longer meets: still refused
    apart = centres.copy()
    apart[:2, 0] *= (a + overlap) / (a - overlap / 2)
    with pytest.raises(InvalidProblemError, match="empty intersection"):
        Region(apart, radii).validate()


def test_validate_refuses_a_region_without_balls() -> None:
    with pytest.raises(InvalidProblemError) as info:
        Region(np.zeros((0, 2)), np.zeros(0)).validate()
    assert info.value.field == "region.radii"


# --- interchange ---------------------------------------------------------------------------------


def test_region_round_trip_keeps_every_ball() -> None:
    reg = Region(
        np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 0.7, 0.1]]), np.array([0.8, 0.8, 0.6])
    )
    back = region_from_dict(json.loads(json.dumps(region_to_dict(reg))), "r", dim=3)
    assert np.array_equal(back.centres, reg.centres) and np.array_equal(back.radii, reg.radii)


def test_booleans_are_not_coordinates_or_radii() -> None:
    with pytest.raises(InvalidProblemError) as info:
        point_from_dict({"x": True, "y": 0.0}, "c")
    assert info.value.field == "c.x"
    with pytest.raises(InvalidProblemError) as info:
        region_from_dict({"kind": "ball", "centre": {"x": 0, "y": 0}, "radius": True}, "r")
    assert info.value.field == "r.radius"


def test_a_link_of_three_nodes_is_refused() -> None:
    with pytest.raises(InvalidProblemError) as info:
        problem_from_dict(
            {"nodes": [0, 1, 2], "links": [[0, 1, 2]], "central_node": 0, "regions": []}
        )
    assert info.value.field == "links[0]"


def test_decision_dict_writes_nan_as_null() -> None:
    pb = problem_from_dict(
        {
            "nodes": [0, 1, 2],
            "links": [[0, 1], [1, 2]],
            "central_node": 1,
            "regions": [
                {"kind": "ball", "centre": {"x": x, "y": 0.0}, "radius": 0.05}
                for x in (0.0, 0.5, 0.95)
            ],
        }
    )
    odd = replace(decide(pb, "greedy"), gap=math.nan)
    data = decision_to_dict(odd)
    assert data["gap"] is None
    json.dumps(data, allow_nan=False)
    assert set(data) == {f.name for f in fields(odd)}


def test_packing_regions_of_two_dimensions_names_the_odd_one() -> None:
    # it was numpy's "could not broadcast input array from shape (1,3) into shape (1,2)"
    with pytest.raises(InvalidProblemError) as info:
        pack_regions([Region.ball([0.0, 0.0], 1.0), Region.ball([0.0, 0.0, 0.0], 1.0)])
    assert info.value.field == "regions[1]" and "dimension 3" in str(info.value)
