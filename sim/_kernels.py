"""The step of :mod:`sim.dynamics`, compiled with numba (same sequence, same arithmetic).

A whole decision period runs in one call, so the per-step Python overhead disappears. The
operations follow :mod:`sim.dynamics` term by term (including the order of the restraint's
accumulations) so that both paths agree to rounding; ``tests/test_sim.py`` compares them.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# numba freezes these module-level ints into the compiled code as constants; its on-disk
# cache is keyed on this file alone, so a change of the slots must come with a touch here
from .state import CENTRAL, DIAMETER, DIRTY, HANDOVER_AT, HANDOVER_TO

__all__ = ["advance"]


@njit(cache=True)
def _hops_from(adj, source, out):  # type: ignore[no-untyped-def]
    n = adj.shape[0]
    for v in range(n):
        out[v] = -1
    out[source] = 0
    queue = np.empty(n, dtype=np.int64)
    queue[0] = source
    head, tail = 0, 1
    while head < tail:
        u = queue[head]
        head += 1
        for w in range(n):
            if adj[u, w] and out[w] < 0:
                out[w] = out[u] + 1
                queue[tail] = w
                tail += 1


@njit(cache=True)
def _diameter(adj):  # type: ignore[no-untyped-def]
    n = adj.shape[0]
    dist = np.empty(n, dtype=np.int64)
    best = 0
    for s in range(n):
        _hops_from(adj, s, dist)
        for v in range(n):
            if dist[v] < 0:
                return -1
            if dist[v] > best:
                best = dist[v]
    return best


@njit(cache=True)
def _gap_norm(ref, step, i, j):  # type: ignore[no-untyped-def]
    s = 0.0
    for d in range(ref.shape[1]):
        q = ref[i, d] - ref[j, d] + step[i, d] - step[j, d]
        s += q * q
    return math.sqrt(s)


@njit(cache=True)
def _restrain(ref, step, li, lj, m, plan_radius, tol, sweeps, corr, count, norms):  # type: ignore[no-untyped-def]
    n, dim = ref.shape
    limit = plan_radius + tol
    for _ in range(sweeps):
        any_bad = False
        for e in range(m):
            norms[e] = _gap_norm(ref, step, li[e], lj[e])
            if norms[e] > limit:
                any_bad = True
        if not any_bad:
            return
        corr[:] = 0.0
        count[:] = 0.0
        # Same accumulation order as numpy's np.add.at: all i-rows, then all j-rows.
        for e in range(m):
            if norms[e] > limit:
                f = 0.5 * (plan_radius / norms[e] - 1.0)
                for d in range(dim):
                    q = ref[li[e], d] - ref[lj[e], d] + step[li[e], d] - step[lj[e], d]
                    corr[li[e], d] += q * f
                count[li[e]] += 1.0
        for e in range(m):
            if norms[e] > limit:
                f = 0.5 * (plan_radius / norms[e] - 1.0)
                for d in range(dim):
                    q = ref[li[e], d] - ref[lj[e], d] + step[li[e], d] - step[lj[e], d]
                    corr[lj[e], d] += -(q * f)
                count[lj[e]] += 1.0
        for v in range(n):
            c = max(count[v], 1.0)
            for d in range(dim):
                step[v, d] = step[v, d] + corr[v, d] / c
    for _ in range(n + 1):
        for e in range(m):
            norms[e] = _gap_norm(ref, step, li[e], lj[e])
        any_bad = False
        for e in range(m):
            if norms[e] > limit:
                any_bad = True
                step[li[e], :] = 0.0
                step[lj[e], :] = 0.0
        if not any_bad:
            return


@njit(cache=True)
def _relink(adj, li, lj, nbr, deg):  # type: ignore[no-untyped-def]
    """Links ``i < j`` in row-major order (as numpy's argwhere) and neighbour lists."""
    n = adj.shape[0]
    m = 0
    for i in range(n):
        deg[i] = 0
    for i in range(n):
        for j in range(n):
            if adj[i, j]:
                nbr[i, deg[i]] = j
                deg[i] += 1
                if i < j:
                    li[m] = i
                    lj[m] = j
                    m += 1
    return m


@njit(cache=True)
def _next_event(delete_at, add_at, confirm_at, news_at, after):  # type: ignore[no-untyped-def]
    """The first step ``>= after`` at which a scheduled event falls (or a huge number)."""
    n = delete_at.shape[0]
    best = np.int64(1) << 62
    for i in range(n):
        for j in range(i + 1, n):
            for v in (delete_at[i, j], add_at[i, j], confirm_at[i, j], news_at[i, j]):
                if after <= v < best:
                    best = v
    return best


@njit(cache=True)
def _dist(a, i, j):  # type: ignore[no-untyped-def]
    s = 0.0
    for d in range(a.shape[1]):
        q = a[i, d] - a[j, d]
        s += q * q
    return math.sqrt(s)


@njit(cache=True)
def advance(  # type: ignore[no-untyped-def]
    pos, ref, goals, real, central, table_time, table_pos, table_ref, sent_time, sent_pos,
    sent_ref, delete_at, add_at, confirm_delay, confirm_at, confirm_ok, news_at, flags,
    amplitudes, wavevectors, frequencies, phases, floats, ints, k0, k1,
    m_real, m_central, m_stressed, m_cost, m_broken, m_diameter, m_central_node,
):  # fmt: skip
    """Advance the state by steps ``k0 .. k1 - 1`` in place, filling the metrics of each.

    The arguments are the arrays of :class:`sim.state.SimState` and of the scenario in
    field order, the constants of :func:`sim.state.constants`, the step range and the
    metric arrays of :class:`sim.state.Metrics` (all but ``decision_time``), as
    ``sim.engine`` passes them; the same step as :func:`sim.dynamics.advance`.

    Examples
    --------
    >>> from sim.config import SimConfig
    >>> from sim.scenario import draw_scenario
    >>> from sim.state import Metrics, constants, initial_state
    >>> cfg = SimConfig(n_robots=4)
    >>> sc = draw_scenario(cfg, 0)
    >>> s, m = initial_state(cfg, sc, 0), Metrics.empty(2)
    >>> advance(
    ...     s.pos, s.ref, sc.goals, s.real, s.central, s.table_time, s.table_pos, s.table_ref,
    ...     s.sent_time, s.sent_pos, s.sent_ref, s.delete_at, s.add_at, s.confirm_delay,
    ...     s.confirm_at, s.confirm_ok, s.news_at, s.flags, sc.amplitudes, sc.wavevectors,
    ...     sc.frequencies, sc.phases, *constants(cfg), 0, 2, m.real_links, m.central_links,
    ...     m.stressed_links, m.cost, m.broken_links, m.diameter, m.central_node,
    ... )
    >>> int(m.real_links[0]) == int(np.triu(initial_state(cfg, sc, 0).real, 1).sum())
    True
    """
    n, dim = pos.shape
    n_modes = amplitudes.shape[0]
    dt, big_r, rho, c_max = floats[0], floats[1], floats[2], floats[3]
    plan_radius, tol, a, b, reach = floats[4], floats[5], floats[6], floats[7], floats[8]
    hop_steps, sweeps = ints[0], ints[1]
    step = np.empty((n, dim))
    drift = np.empty((n, dim))
    hops = np.empty(n, dtype=np.int64)
    corr = np.empty((n, dim))
    count = np.empty(n)
    norms = np.empty(n * n)
    li = np.empty(n * n, dtype=np.int64)
    lj = np.empty(n * n, dtype=np.int64)
    nbr = np.empty((n, n), dtype=np.int64)
    deg = np.empty(n, dtype=np.int64)
    # The link lists change only with the real graph; events only at scheduled steps.
    m = _relink(real, li, lj, nbr, deg)
    next_event = _next_event(delete_at, add_at, confirm_at, news_at, k0 + 1)
    n_central = 0
    for i in range(n):
        for j in range(i + 1, n):
            if central[i, j]:
                n_central += 1
    for k in range(k0, k1):
        # 1. metrics of step k
        if flags[DIRTY]:
            flags[DIAMETER] = _diameter(real)
            flags[DIRTY] = 0
        cost, stressed = 0.0, 0
        for e in range(m):
            excess = _dist(pos, li[e], lj[e]) - rho * big_r
            if excess > 0.0:
                stressed += 1
                cost += c_max * excess
        m_real[k] = m
        m_central[k] = n_central
        m_stressed[k] = stressed
        m_cost[k] = cost
        m_diameter[k] = flags[DIAMETER]
        m_central_node[k] = flags[CENTRAL]
        # 2. planning: toward the goals, restrained by the kept links
        for i in range(n):
            s = 0.0
            for d in range(dim):
                g = goals[i, d] - ref[i, d]
                s += g * g
            dist = math.sqrt(s)
            scale = reach / max(dist, 1e-300) if dist > reach else 1.0
            for d in range(dim):
                step[i, d] = (goals[i, d] - ref[i, d]) * scale
        _restrain(ref, step, li, lj, m, plan_radius, tol, sweeps, corr, count, norms)
        # 3. tracking with the current held over the step
        t = k * dt
        for i in range(n):
            for d in range(dim):
                drift[i, d] = 0.0
            for mode in range(n_modes):
                ph = 0.0
                for d in range(dim):
                    ph += pos[i, d] * wavevectors[mode, d]
                w = math.sin(ph - frequencies[mode] * t + phases[mode])
                for d in range(dim):
                    drift[i, d] += w * amplitudes[mode, d]
        for i in range(n):
            for d in range(dim):
                new_ref = ref[i, d] + step[i, d]
                pos[i, d] = new_ref + a * (pos[i, d] - ref[i, d]) + b * drift[i, d]
                ref[i, d] = new_ref
        # 4. breaks
        n_broken = 0
        for e in range(m):
            if _dist(pos, li[e], lj[e]) > big_r + 2.0 * tol:  # as in dynamics._breaks
                real[li[e], lj[e]] = False
                real[lj[e], li[e]] = False
                delete_at[li[e], lj[e]] = -1
                n_broken += 1
        relink = n_broken > 0
        if n_broken:
            m_broken[k] = n_broken
            flags[DIRTY] = 1
            _hops_from(real, flags[CENTRAL], hops)
            for e in range(m):
                i, j = li[e], lj[e]
                if not real[i, j]:
                    hi, hj = hops[i], hops[j]
                    if hi >= 0 and (hj < 0 or hi <= hj):
                        news_at[i, j] = k + 1 + hop_steps * hi
                    elif hj >= 0:
                        news_at[i, j] = k + 1 + hop_steps * hj
                    next_event = min(next_event, news_at[i, j])
        # 5. events of step k + 1
        kk = k + 1
        if next_event == kk:
            relink |= _events(
                kk, pos, ref, real, central, delete_at, add_at, confirm_delay, confirm_at,
                confirm_ok, news_at, flags, big_r, plan_radius, tol,
            )  # fmt: skip
            next_event = _next_event(delete_at, add_at, confirm_at, news_at, kk + 1)
            n_central = 0
            for i in range(n):
                for j in range(i + 1, n):
                    if central[i, j]:
                        n_central += 1
        if flags[HANDOVER_AT] == kk:
            flags[CENTRAL] = flags[HANDOVER_TO]
            flags[HANDOVER_AT] = -1
        if relink:
            m = _relink(real, li, lj, nbr, deg)
        # 6. communication round
        if kk % hop_steps == 0:
            _communicate(
                kk * dt, pos, ref, nbr, deg, table_time, table_pos, table_ref, sent_time,
                sent_pos, sent_ref,
            )  # fmt: skip


@njit(cache=True)
def _events(  # type: ignore[no-untyped-def]
    kk, pos, ref, real, central, delete_at, add_at, confirm_delay, confirm_at, confirm_ok,
    news_at, flags, big_r, plan_radius, tol,
):  # fmt: skip
    """Apply every event of step ``kk``; return whether the real graph changed."""
    n = pos.shape[0]
    changed = False
    for i in range(n):
        for j in range(i + 1, n):
            if delete_at[i, j] == kk:
                real[i, j] = False
                real[j, i] = False
                delete_at[i, j] = -1
                flags[DIRTY] = 1
                changed = True
    for i in range(n):
        for j in range(i + 1, n):
            if add_at[i, j] == kk:
                ok = (
                    _dist(ref, i, j) <= plan_radius + tol
                    and _dist(pos, i, j) <= big_r
                    and not real[i, j]
                )
                if ok:
                    real[i, j] = True
                    real[j, i] = True
                    changed = True
                confirm_ok[i, j] = ok
                confirm_at[i, j] = kk + confirm_delay[i, j]
                add_at[i, j] = -1
                flags[DIRTY] = 1
    for i in range(n):
        for j in range(i + 1, n):
            if confirm_at[i, j] == kk:
                if confirm_ok[i, j] and real[i, j]:
                    central[i, j] = True
                    central[j, i] = True
                confirm_at[i, j] = -1
    for i in range(n):
        for j in range(i + 1, n):
            if news_at[i, j] == kk:
                central[i, j] = False
                central[j, i] = False
                news_at[i, j] = -1
    return changed


@njit(cache=True)
def _communicate(  # type: ignore[no-untyped-def]
    now, pos, ref, nbr, deg, table_time, table_pos, table_ref, sent_time, sent_pos, sent_ref
):  # fmt: skip
    """One round: merge the neighbours' broadcast tables, refresh own entries, broadcast."""
    n, dim = pos.shape
    for r in range(n):
        for i in range(n):
            best_t, best_k = -np.inf, -1
            # neighbours in increasing index order, as numpy's argmax picks the first best
            for e in range(deg[r]):
                q = nbr[r, e]
                if sent_time[q, i] > best_t:
                    best_t, best_k = sent_time[q, i], q
            if best_k >= 0 and best_t > table_time[r, i]:
                table_time[r, i] = best_t
                for d in range(dim):
                    table_pos[r, i, d] = sent_pos[best_k, i, d]
                    table_ref[r, i, d] = sent_ref[best_k, i, d]
    for r in range(n):
        table_time[r, r] = now
        for d in range(dim):
            table_pos[r, r, d] = pos[r, d]
            table_ref[r, r, d] = ref[r, d]
    for r in range(n):
        for i in range(n):
            sent_time[r, i] = table_time[r, i]
            for d in range(dim):
                sent_pos[r, i, d] = table_pos[r, i, d]
                sent_ref[r, i, d] = table_ref[r, i, d]
