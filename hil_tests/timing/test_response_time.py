"""The revised CAN response-time analysis against the example Davis et al. (2007) use to
refute the original analysis, worked by hand, and its edge cases."""

from __future__ import annotations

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
