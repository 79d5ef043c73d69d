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

from dataclasses import dataclass, field

from bench.bus.wire import INTERMISSION_BITS, arbitration_key

NS_PER_S = 1_000_000_000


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
    may already be on the wire when a message is queued."""
    tau = (NS_PER_S + bitrate // 2) // bitrate
    blockers = [
        (arbitration_key(s.can_id, s.extended, False),
         s.wcet_ns if s.wcet_ns is not None else worst_case_bits(s.dlc, s.extended) * tau)
        for s in sporadic or []
    ]
    ordered = sorted(messages, key=lambda m: arbitration_key(m.can_id, m.extended, False))
    wcets, bits = [], []
    for m in ordered:
        b = worst_case_bits(m.dlc, m.extended)
        bits.append(b)
        wcets.append(m.wcet_ns if m.wcet_ns is not None else b * tau)
    results = []
    for i, m in enumerate(ordered):
        c = wcets[i]
        key = arbitration_key(m.can_id, m.extended, False)
        blocking = max([*wcets[i + 1 :], *(w for k, w in blockers if k > key)], default=0)
        deadline = m.deadline_ns if m.deadline_ns is not None else m.period_ns
        hp = list(zip(wcets[:i], ordered[:i], strict=True))
        level_u = sum(ck / mk.period_ns for ck, mk in [*hp, (c, m)])
        response: int | None = None
        instances, per_instance = 0, []
        if level_u < 1:  # otherwise the level-m busy period never ends
            busy = c
            while True:
                nxt = blocking + sum(_ceil_div(busy + mk.jitter_ns, mk.period_ns) * ck
                                     for ck, mk in [*hp, (c, m)])
                if nxt == busy:
                    break
                busy = nxt
            instances = _ceil_div(busy + m.jitter_ns, m.period_ns)
            w = blocking
            for q in range(instances):
                w = max(w, blocking + q * c)
                while True:
                    nxt = blocking + q * c + sum(
                        _ceil_div(w + mk.jitter_ns + tau, mk.period_ns) * ck for ck, mk in hp)
                    if nxt == w:
                        break
                    w = nxt
                per_instance.append(m.jitter_ns + w - q * m.period_ns + c)
            response = max(per_instance)
        results.append(ResponseTime(
            m.name, m.can_id, m.dlc, m.period_ns, bits[i], c, c / m.period_ns, blocking,
            instances, response, deadline, per_instance,
        ))
    return results


def line_load(results: list[ResponseTime]) -> float:
    """Worst-case utilisation of the line: sum of C / T."""
    return sum(r.utilisation for r in results)
