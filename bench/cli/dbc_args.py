"""``--dbc [CHANNEL[:NAME]=]FILE``, the one form every command that decodes takes (decode,
monitor, timing): which DBC describes which channel, and what the line is called in output.

A DBC given with ``CHANNEL=`` describes that channel only; one given without describes every
channel not named elsewhere, each on its own (a two-line log is never folded into one line).
A frame on a channel that no DBC describes is not decoded, and the command says how many
there were. A log whose format keeps no channels (CSV) has one channel, so a single DBC
describes it whatever channel it names. Channels are compared as text: a BLF or ASC numbers
its channels (``0``, ``1``), a kernel line has its name.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bench.errors import ConfigError

ANY = None  # the channel of a DBC given without CHANNEL=
HELP = ("the DBC of a channel, as [CHANNEL[:NAME]=]FILE (repeat for more): "
        "0:palexo.left=palexo_left.dbc; NAME is the line's name in the output (default: "
        "the channel); without CHANNEL=, the DBC of every channel not named")


@dataclass(frozen=True)
class ChannelDbc:
    channel: str | None  # ANY: every channel not named
    name: str | None
    path: Path
    db: Any

    def label(self, channel: str) -> str:
        return self.name or channel or self.channel or self.path.stem


class DbcMap:
    """The parsed ``--dbc`` options: the DBC and the label of each channel."""

    def __init__(self, items: list[ChannelDbc]) -> None:
        self.items = items
        self.named = {item.channel: item for item in items if item.channel is not ANY}
        self.default = next((item for item in items if item.channel is ANY), None)

    @classmethod
    def parse(cls, texts: list[str], option: str = "--dbc") -> DbcMap:
        from bench.contract.dbc import load_dbc

        items: list[ChannelDbc] = []
        seen: set[str | None] = set()
        for text in texts:
            channel: str | None
            key, sep, file = text.partition("=")
            if not sep or Path(text).is_file():
                channel, name, file = ANY, None, text
            else:
                channel, _, label = key.partition(":")
                name = label or None
                if not channel or not file:
                    raise ConfigError(f"{option} {text!r}: write [CHANNEL[:NAME]=]FILE")
            if channel in seen:
                raise ConfigError(f"{option}: two DBC files for "
                                  f"{'every channel' if channel is ANY else 'channel ' + channel}")
            seen.add(channel)
            items.append(ChannelDbc(channel, name, Path(file), load_dbc(Path(file))))
        return cls(items)

    def lookup(self, channel: str) -> ChannelDbc | None:
        if channel == "" and self.default is None and len(self.items) == 1:
            return self.items[0]  # a log without channels has one: the one DBC given is its
        return self.named.get(channel, self.default)

    def require(self, channels: list[str], option: str = "--dbc") -> dict[str, ChannelDbc]:
        """The DBC of each of ``channels`` (live commands: every channel watched needs one),
        and no DBC for a channel that is not watched."""
        unknown = sorted(set(self.named) - set(channels))
        if unknown:
            raise ConfigError(f"{option} for {', '.join(unknown)}, which no --channel names")
        out = {}
        for channel in channels:
            item = self.lookup(channel)
            if item is None:
                raise ConfigError(f"no {option} for channel {channel} (give {channel}=FILE)")
            out[channel] = item
        return out


def report_undescribed(counts: dict[str, int], command: str) -> None:
    """Say on stderr how many frames were left out because no DBC describes their channel."""
    import sys

    for channel, count in sorted(counts.items()):
        print(f"hil-bench {command}: {count} frame(s) on channel {channel or '(none)'} left "
              f"out: no --dbc for it (give {channel or 'CHANNEL'}=FILE or a DBC for every "
              "channel)", file=sys.stderr)
