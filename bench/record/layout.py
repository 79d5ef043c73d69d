"""Where everything goes in a recording (entity paths) and how the viewer shows it by default
(the blueprint embedded in each recording).

- ``/can/<line>/<message>/<signal>``: every signal of every decoded frame (scalars)
- ``/can/<line>/stats/{load_percent,frames_per_s,error_frames}``: per 100 ms of bus time
- ``/nodes/<node>/{cpu_load_percent,overruns,tec,rec}``: each board's counters at the end
- ``/plant/...``: the plant's truth (SEM forces, the scale, the insole, contacts)
- ``/events``: scenario phases, faults and verdicts (text log)
- ``/world/<leg>/{leg,chains}``: thigh, shank and foot, and the two cylinders, in 3D

One timeline, ``bus_time``, a duration: virtual and real runs read the same.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import rerun.blueprint as rrb

TIMELINE = "bus_time"


def signal_path(line: str, message: str, signal: str) -> str:
    return f"/can/{line}/{message}/{signal}"


def stats_path(line: str, what: str) -> str:
    return f"/can/{line}/stats/{what}"


def node_path(node: str, what: str) -> str:
    return f"/nodes/{node}/{what}"


def plant_path(what: str) -> str:
    return "/plant/" + what.replace(".", "/")


def sender_groups(dbs: Sequence[Any]) -> dict[str, list[str]]:
    """Each sending node's messages over ``dbs``, for the blueprint (a tab per node)."""
    groups: dict[str, list[str]] = {}
    for db in dbs:
        for spec in db.messages:
            for sender in spec.senders:
                groups.setdefault(sender, []).append(spec.name)
    return groups


def serial_path(link: str, what: str) -> str:
    """A decoded field of a serial link's frames (the KNEE GUI telemetry: /serial/gui/...)."""
    return f"/serial/{link}/{what}"


EVENTS = "/events"
WORLD = "/world"


def blueprint(lines: Sequence[str], groups: Mapping[str, Sequence[str]]) -> rrb.Blueprint:
    """Time series grouped per node (``groups``: node -> its messages) and per line's
    statistics, the events log and the 3D view."""
    per_node = [
        rrb.TimeSeriesView(name=node, contents=[f"/can/{line}/{message}/**"
                                                for line in lines for message in messages])
        for node, messages in groups.items()
    ]
    stats = [rrb.TimeSeriesView(name=f"{line} bus", origin=f"/can/{line}/stats")
             for line in lines]
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Tabs(*per_node, name="nodes"),
            rrb.Vertical(
                rrb.Spatial3DView(name="legs", origin=WORLD),
                rrb.Tabs(*stats, rrb.TimeSeriesView(name="plant", origin="/plant"),
                         name="bus and plant"),
                rrb.TextLogView(name="events", origin=EVENTS),
            ),
            column_shares=[3, 2],
        ),
        collapse_panels=True,
    )
