"""Worst-case response times of CAN messages: the revised analysis of Davis, Burns, Bril and
Lukkien, "Controller Area Network (CAN) schedulability analysis: Refuted, revisited and
revised", Real-Time Systems 35 (2007) 239-272, Section 4 (exact, with the busy period and
every instance in it).

For message m with period T, queuing jitter J, deadline D and worst-case transmission time C
(stuff bits at their maximum, the 3-bit intermission included, Eq. 1 with g = 34 or 54):

* blocking by one lower-priority frame already on the wire: B_m = max C_k over lower priorities;
* level-m busy period: t = B_m + sum over k of higher-or-equal priority of ceil((t + J_k)/T_k) C_k;
* instances in it: Q_m = ceil((t + J_m) / T_m);
* queuing delay of instance q: w(q) = B_m + q C_m + sum over higher priorities of
  ceil((w(q) + J_k + tau_bit) / T_k) C_k;
* response time: R_m = max over q of J_m + w(q) - q T_m + C_m; schedulable if R_m <= D_m.

Times are integer nanoseconds, so the fixed points are exact. A set whose utilisation reaches
1 has no finite busy period; its messages are reported unschedulable.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field

import numpy as np

from bench.bus.wire import INTERMISSION_BITS, arbitration_key
from bench.units import NS_PER_S


@dataclass
class MessageTiming:
    """One message to analyse (``wcet_ns`` None: computed from the DLC, worst-case stuffing)."""

    name: str
    can_id: int
    dlc: int
    period_ns: int
    extended: bool = False
    jitter_ns: int = 0
    deadline_ns: int | None = None
    wcet_ns: int | None = None


@dataclass
class ResponseTime:
    name: str
    can_id: int
    dlc: int
    period_ns: int
    bits: int  # worst-case bits including the intermission
    wcet_ns: int
    utilisation: float
    blocking_ns: int
    instances: int
    response_ns: int | None  # None: no finite bound
    deadline_ns: int
    instance_responses: list[int] = field(default_factory=list)

    @property
    def slack_ns(self) -> int | None:
        return None if self.response_ns is None else self.deadline_ns - self.response_ns

    @property
    def misses_deadline(self) -> bool:
        return self.response_ns is None or self.response_ns > self.deadline_ns


def worst_case_bits(dlc: int, extended: bool) -> int:
    """Davis Eq. 1 in bits: g + 8s + 13 + floor((g + 8s - 1) / 4), intermission included."""
    g = 54 if extended else 34
    return g + 8 * dlc + 10 + INTERMISSION_BITS + (g + 8 * dlc - 1) // 4


def _ceil_div(a: int, b: int) -> int:
    return -(-a // b)


def analyse(messages: list[MessageTiming], bitrate: int,
            sporadic: list[MessageTiming] | None = None) -> list[ResponseTime]:
    """Response times of ``messages`` on one line, highest priority first. ``sporadic``
    messages (no period: event-driven) are not analysed but can block: a lower-priority one
    may already be on the wire when a message is queued. The sums over the higher priorities
    are numpy's, in exact int64 nanoseconds (a DBC of 10,000 messages took 143 s in Python)."""
    tau = (NS_PER_S + bitrate // 2) // bitrate
    ordered = sorted(messages, key=lambda m: arbitration_key(m.can_id, m.extended, False))
    bits = [worst_case_bits(m.dlc, m.extended) for m in ordered]
    wcets = np.array([m.wcet_ns if m.wcet_ns is not None else b * tau
                      for m, b in zip(ordered, bits, strict=True)], dtype=np.int64)
    periods = np.array([m.period_ns for m in ordered], dtype=np.int64)
    jitters = np.array([m.jitter_ns for m in ordered], dtype=np.int64)
    blocking = _blocking(ordered, wcets, sporadic or [], tau)
    level_u = np.cumsum(wcets / periods) if ordered else np.zeros(0)  # levels 0..i
    results = []
    for i, m in enumerate(ordered):
        c, b = int(wcets[i]), int(blocking[i])
        response: int | None = None
        instances, per_instance = 0, []
        if level_u[i] < 1:  # otherwise the level-m busy period never ends
            busy = _fixed_point(c, b, wcets[:i + 1], periods[:i + 1], jitters[:i + 1])
            instances = _ceil_div(busy + m.jitter_ns, m.period_ns)
            higher = (wcets[:i], periods[:i], jitters[:i] + tau)
            w = b
            for q in range(instances):
                w = _fixed_point(max(w, b + q * c), b + q * c, *higher)
                per_instance.append(m.jitter_ns + w - q * m.period_ns + c)
            response = max(per_instance)
        deadline = m.deadline_ns if m.deadline_ns is not None else m.period_ns
        results.append(ResponseTime(
            m.name, m.can_id, m.dlc, m.period_ns, bits[i], c, c / m.period_ns, b,
            instances, response, deadline, per_instance,
        ))
    return results


def _fixed_point(start: int, base: int, wcets: np.ndarray, periods: np.ndarray,
                 jitters: np.ndarray) -> int:
    """The least t from ``start`` with t = base + sum of ceil((t + J_k) / T_k) C_k (the
    interference of these messages within t)."""
    t = start
    while (following := base + int((-((-(t + jitters)) // periods) * wcets).sum())) != t:
        t = following
    return t


def _blocking(ordered: list[MessageTiming], wcets: np.ndarray,
              sporadic: list[MessageTiming], tau: int) -> np.ndarray:
    """B_m: the longest lower-priority frame, periodic or sporadic, for each message."""
    count = len(ordered)
    later = np.zeros(count, dtype=np.int64)  # max over the periodic ones after each
    if count > 1:
        later[:-1] = np.maximum.accumulate(wcets[::-1])[::-1][1:]
    if not sporadic:
        return later
    keyed = sorted((arbitration_key(s.can_id, s.extended, False),
                    s.wcet_ns if s.wcet_ns is not None else worst_case_bits(s.dlc, s.extended)
                    * tau) for s in sporadic)
    keys = [k for k, _ in keyed]
    tail = np.maximum.accumulate(np.array([w for _, w in keyed], dtype=np.int64)[::-1])[::-1]
    for i, m in enumerate(ordered):
        at = bisect.bisect_right(keys, arbitration_key(m.can_id, m.extended, False))
        if at < len(keys):
            later[i] = max(int(later[i]), int(tail[at]))
    return later


def line_load(results: list[ResponseTime]) -> float:
    """Worst-case utilisation of the line: sum of C / T."""
    return sum(r.utilisation for r in results)
