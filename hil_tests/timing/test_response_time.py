"""The revised CAN response-time analysis against the example Davis et al. (2007) use to
refute the original analysis, worked by hand, and its edge cases."""

from __future__ import annotations

import hypothesis.strategies as st
from hypothesis import given, settings

from bench.timing.response_time import MessageTiming, analyse, line_load, worst_case_bits

MS = 1_000_000


def davis_example() -> list[MessageTiming]:
    # 125 kbit/s (tau_bit = 8 us), three messages with C = 1 ms: A every 2.5 ms, B and C
    # every 3.5 ms, priorities A > B > C.
    return [
        MessageTiming("C", 0x300, 8, 3500_000, wcet_ns=1 * MS),
        MessageTiming("A", 0x100, 8, 2500_000, wcet_ns=1 * MS),
        MessageTiming("B", 0x200, 8, 3500_000, wcet_ns=1 * MS),
    ]


def test_davis_example_by_hand() -> None:
    # A: blocked 1 ms by B or C, then 1 ms on the wire: R = 2 ms.
    # B: busy period t = 1 + 2 (A) + 2 (B) = 5 ms -> 2 instances;
    #    q=0: w = 1 + 1 (A) = 2, R = 3 ms; q=1: w = 1 + 1 + 2 (A) = 4, R = 4 - 3.5 + 1 = 1.5 ms.
    # C: no blocking; busy period 7 ms -> 2 instances;
    #    q=0: w = 1 (A) + 1 (B) = 2, R = 3 ms; q=1: w = 1 + 3 (A) + 2 (B) = 6, R = 6 - 3.5 + 1
    #    = 3.5 ms: the second instance is the worst, which the original analysis missed.
    results = analyse(davis_example(), 125_000)
    assert [r.name for r in results] == ["A", "B", "C"]
    assert [r.blocking_ns for r in results] == [1 * MS, 1 * MS, 0]
    assert [r.instances for r in results] == [1, 2, 2]
    assert [r.instance_responses for r in results] == [
        [2 * MS], [3 * MS, 1500_000], [3 * MS, 3500_000]]
    assert [r.response_ns for r in results] == [2 * MS, 3 * MS, 3500_000]
    assert [r.slack_ns for r in results] == [500_000, 500_000, 0]
    assert not any(r.misses_deadline for r in results)
    assert round(line_load(results), 4) == round(1 / 2.5 + 2 / 3.5, 4)


def test_jitter_can_make_the_lowest_message_miss() -> None:
    messages = davis_example()
    messages[0].jitter_ns = 100_000  # C queued up to 0.1 ms late
    c = next(r for r in analyse(messages, 125_000) if r.name == "C")
    assert c.response_ns == 3600_000 and c.misses_deadline


def test_overload_has_no_finite_bound() -> None:
    messages = [MessageTiming(f"M{i}", 0x100 + i, 8, 1 * MS) for i in range(8)]  # 8 x 135 us
    results = analyse(messages, 1_000_000)
    assert line_load(results) > 1
    assert results[-1].response_ns is None and results[-1].misses_deadline
    assert results[0].response_ns is not None  # the highest ones still have a bound


def test_worst_case_bits_include_stuffing_and_intermission() -> None:
    assert worst_case_bits(8, False) == 135 and worst_case_bits(0, False) == 55
    assert worst_case_bits(8, True) == 160 and worst_case_bits(0, True) == 80


def reference(messages: list[MessageTiming], bitrate: int,
              sporadic: list[MessageTiming]) -> list[tuple[int, int, int | None]]:
    """Davis's equations (see bench.timing.response_time) written out term by term in plain
    Python, the test's oracle: (blocking, instances, response) per message in priority order."""
    from bench.bus.wire import arbitration_key

    tau = (10**9 + bitrate // 2) // bitrate

    def key(m: MessageTiming) -> int:
        return arbitration_key(m.can_id, m.extended, False)

    def wcet(m: MessageTiming) -> int:
        return m.wcet_ns if m.wcet_ns is not None else worst_case_bits(m.dlc, m.extended) * tau

    ordered = sorted(messages, key=key)
    out = []
    for i, m in enumerate(ordered):
        c = wcet(m)
        blocking = max([wcet(k) for k in ordered[i + 1:]]
                       + [wcet(s) for s in sporadic if key(s) > key(m)], default=0)
        hp = ordered[:i]
        if sum(wcet(k) / k.period_ns for k in [*hp, m]) >= 1:
            out.append((blocking, 0, None))
            continue
        busy = c
        while (nxt := blocking + sum(-(-(busy + k.jitter_ns) // k.period_ns) * wcet(k)
                                     for k in [*hp, m])) != busy:
            busy = nxt
        instances = -(-(busy + m.jitter_ns) // m.period_ns)
        w, worst = blocking, 0
        for q in range(instances):
            w = max(w, blocking + q * c)
            while (nxt := blocking + q * c + sum(
                    -(-(w + k.jitter_ns + tau) // k.period_ns) * wcet(k) for k in hp)) != w:
                w = nxt
            worst = max(worst, m.jitter_ns + w - q * m.period_ns + c)
        out.append((blocking, instances, worst))
    return out


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 0x7FF), st.integers(0, 8),
                          st.sampled_from([1, 2, 4, 5, 10, 20, 100]), st.integers(0, 500),
                          st.booleans()), min_size=1, max_size=40, unique_by=lambda t: t[0]),
       st.sampled_from([125_000, 250_000, 500_000, 1_000_000]))
def test_the_vectorised_analysis_equals_the_equations_term_by_term(
        specs: list[tuple[int, int, int, int, bool]], bitrate: int) -> None:
    messages = [MessageTiming(f"M{can_id:x}", can_id, dlc, period * MS, jitter_ns=jitter * 1000)
                for can_id, dlc, period, jitter, event in specs if not event]
    sporadic = [MessageTiming(f"E{can_id:x}", can_id, dlc, 0)
                for can_id, dlc, _, _, event in specs if event]
    got = [(r.blocking_ns, r.instances, r.response_ns)
           for r in analyse(messages, bitrate, sporadic=sporadic)]
    assert got == reference(messages, bitrate, sporadic)
