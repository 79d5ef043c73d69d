"""The benchmark report's output: Markdown tables and one PNG per measurement.

Each figure's footer names the command that made it and the machine; the tables carry the
same numbers, and the ratio each compares is said in its heading.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def table(rows: list[dict[str, Any]], columns: list[tuple[str, str]]) -> str:
    head = "| " + " | ".join(title for _, title in columns) + " |"
    rule = "| " + " | ".join("---" for _ in columns) + " |"
    body = ["| " + " | ".join(cell(row[key]) for key, _ in columns) + " |" for row in rows]
    return "\n".join([head, rule, *body])


def cell(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:,.3g}" if abs(value) < 100 else f"{value:,.0f}"
    return f"{value:,}" if isinstance(value, int) else str(value)


def figure(path: Path, title: str, xlabel: str, ylabel: str, series: dict[str, tuple[list[Any],
           list[float]]], footer: str, logx: bool = False, logy: bool = False) -> None:
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for label, (xs, ys) in series.items():
        ax.plot(xs, ys, marker="o", label=label)
    ax.set(title=title, xlabel=xlabel, ylabel=ylabel)
    if logx:  # ticks at the values measured, written out
        ax.set_xscale("log")
        ticks = sorted({x for xs, _ in series.values() for x in xs})
        ax.set_xticks(ticks, [f"{x:,}" for x in ticks])
        ax.minorticks_off()
    if logy:
        ax.set_yscale("log")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.text(0.01, 0.01, footer, fontsize=7, color="gray")
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_report(results: dict[str, list[dict[str, Any]]], docs: Path, in_docs: bool,
                 command: str, machine: str) -> Path:
    figures = docs / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    footer = f"{command} · {machine}"
    sections = [f"# Benchmark report\n\nWritten by `{command}` on {machine}. Medians of the "
                "runs; docs/performance.md says what bounds each figure.\n"]

    def add(name: str, heading: str, text: str) -> None:
        link = f"figures/bench_{name}.png"
        sections.append(f"## {heading}\n\n![{heading}]({link})\n\n{text}\n")

    b = results["boards"]
    placements = sorted({r["placement"] for r in b})
    figure(figures / "bench_boards.png", "Real-time factor against the number of boards",
           "boards (sampler at 250 Hz, 16 a 1 Mbit/s line)", "bus s per wall s (virtual time)",
           {p: ([r["boards"] for r in b if r["placement"] == p],
                [r["realtime_factor"] for r in b if r["placement"] == p]) for p in placements},
           footer, logx=True)
    per_board = {r["boards"]: r["realtime_factor"] for r in b if r["placement"] == "per-board"}
    for row in b:
        row["vs_per_board"] = row["realtime_factor"] / per_board[row["boards"]]
    add("boards", "Boards and placement", table(b, [
        ("boards", "boards"), ("placement", "placement"),
        ("realtime_factor", "real-time factor (running)"),
        ("vs_per_board", "this / one process per board")]))

    s = results["saturated"]
    figure(figures / "bench_saturated.png", "A saturated line: throughput against bitrate",
           "bitrate (bit/s)", "frames per wall second",
           {"kernel (virtual time)": ([r["bitrate"] for r in s],
                                      [r["frames_per_wall_s"] for r in s]),
            "the wire in real time (peer)": ([r["bitrate"] for r in s],
                                             [r["frames_per_wall_s"] / r["realtime_factor"]
                                              for r in s])}, footer, logx=True)
    add("saturated", "A saturated line", table(s, [
        ("bitrate", "bitrate"), ("frames_per_wall_s", "frames per wall s"),
        ("realtime_factor", "real-time factor (the wire in real time is 1)"),
        ("load_percent", "load %")]))

    load = results["load"]
    kinds = sorted({r["wakes"] for r in load})
    curves = {f"wakes {kind}": ([r["load_percent"] for r in load if r["wakes"] == kind],
                                [r["wall_per_bus_s"] for r in load if r["wakes"] == kind])
              for kind in kinds}
    every = sorted(r["load_percent"] for r in load)
    curves["real time"] = ([every[0], every[-1]], [1.0, 1.0])
    figure(figures / "bench_load.png", "Wall time per bus second against bus load",
           "bus load (%)", "wall s per bus s", curves, footer)
    add("load", "Bus load", table(load, [
        ("wakes", "sender's wakes"), ("load_percent", "load %"),
        ("wall_per_bus_s", "wall s per bus s (real time: 1)"),
        ("frames_per_wall_s", "frames per wall s")]) + "\n\nOne timed sender, IDs every 1 ms "
        "(100 %: its queue kept full, topped up every 1 ms); *one per frame*: each ID at a phase "
        "of its own, a wake per frame; *one per 1 ms*: every ID at one phase. The two rows of "
        "one ID (~12 %) are the same job measured twice: their difference is the machine's "
        "noise.")

    d = results["decode"]
    series: dict[str, tuple[list[Any], list[float]]] = {}
    for job in sorted({r["job"] for r in d}):
        rows = [r for r in d if r["job"] == job]
        series[f"bench: {job}"] = ([r["frames"] for r in rows],
                                   [r["frames"] / r["bench_s"] for r in rows])
        series[f"peer: {job}"] = ([r["frames"] for r in rows],
                                  [r["frames"] / r["peer_s"] for r in rows])
    figure(figures / "bench_decode.png", "Decoding a log, whole processes",
           "frames in the log", "frames per wall second", series, footer, logx=True, logy=True)
    for row in d:
        row["ratio"] = row["peer_s"] / row["bench_s"]
    add("decode", "Decoding against its peers", table(d, [
        ("frames", "frames"), ("job", "job"), ("bench_s", "bench s"), ("peer_s", "peer s"),
        ("ratio", "peer / bench")]))

    r = results["recorder"]
    figure(figures / "bench_recorder.png", "Recording to Rerun: samples per second",
           "frames", "samples per wall second",
           {"columnar (the bench)": ([x["frames"] for x in r],
                                     [x["columnar_samples_per_s"] for x in r]),
            "one rr.log per sample (peer)": ([x["frames"] for x in r],
                                             [x["per_sample_samples_per_s"] for x in r])},
           footer, logx=True, logy=True)
    add("recorder", "The recorder", table(r, [
        ("frames", "frames"), ("samples", "samples"),
        ("columnar_samples_per_s", "columnar samples/s"),
        ("per_sample_samples_per_s", "per-sample samples/s")]))

    lag = results["lag"]
    names = [x["source"] for x in lag]
    figure(figures / "bench_lag.png", "Real-time delivery lag behind the wall clock",
           "source", "ms", {**{f"{where} {p}": (names, [x[f"{where}_{p}_ms"] for x in lag])
                               for where in ("client", "kernel") for p in ("p50", "p99")},
                            "goal: p99 <= 1 ms": (names, [1.0] * len(names))},
           footer, logy=True)
    add("lag", "Real-time lag", table(lag, [
        ("source", "source"), ("client_p50_ms", "client p50 ms"),
        ("client_p99_ms", "client p99 ms (goal <= 1)"), ("kernel_p50_ms", "kernel p50 ms"),
        ("kernel_p99_ms", "kernel p99 ms")]))

    report = docs / ("benchmark-report.md" if in_docs else "report.md")
    report.write_text("\n".join(sections))
    return report
