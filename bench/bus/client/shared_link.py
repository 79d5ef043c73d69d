"""One connection to the kernel for every participant of a process (packed boards).

Each participant keeps a :class:`ChannelLink`, a :class:`~bench.bus.client.link.Link` in all it
does (greeting, opening lines, replies, packets), but its packets travel on a channel of the
process's one :class:`SharedConnection` (BUNDLE, :mod:`bench.bus.protocol`). What the boards of
the process send while it handles one wake is queued and leaves as one packet at
:meth:`SharedConnection.flush`; what the kernel has for them at one instant comes as one. So a
process that hosts fifteen boards costs the kernel one send and one read per instant, where
fifteen connections cost fifteen of each; what each board sees is the same packets as on a
connection of its own.
"""

from __future__ import annotations

import contextlib
import itertools
import os

from bench.bus import protocol as p
from bench.bus.client.link import Link, connect, receive
from bench.bus.paths import resolve_socket_path
from bench.errors import KernelStopped, ProtocolError


class SharedConnection:
    """The socket, the packets queued for it, and its channels by number."""

    def __init__(self, socket_path: str | os.PathLike[str] | None = None) -> None:
        self.path = resolve_socket_path(socket_path)
        self.sock = connect(self.path)
        self.channels: dict[int, ChannelLink] = {}
        self.out: list[bytes] = []
        self._numbers = itertools.count()

    def channel(self, name: str, timed: bool = True) -> ChannelLink:
        """A new participant ``name`` on this connection (greeted before it returns)."""
        return ChannelLink(self, next(self._numbers), name, timed)

    def queue(self, channel: int, packet: bytes) -> None:
        self.out.append(p.BUNDLE_ENTRY.pack(channel, len(packet)) + packet)

    def flush(self) -> None:
        """Send what the channels queued, as few BUNDLE packets as fit."""
        if not self.out:
            return
        out, self.out = self.out, []
        try:
            for body in p.bundles(out):
                self.sock.sendall(bytes((p.BUNDLE,)) + body)
        except OSError as exc:
            raise KernelStopped(f"the kernel at {self.path} went away ({exc})") from None

    def read(self, timeout: float | None) -> bool:
        """Read one packet into its channels' backlogs; False if ``timeout`` passed first."""
        packet = receive(self.sock, self.path, timeout)
        if packet is None:
            return False
        if packet[0] != p.BUNDLE:
            raise ProtocolError(f"a packet of type 0x{packet[0]:02X} on a shared connection")
        for channel, body in p.iter_bundle(memoryview(packet)[1:]):
            link = self.channels.get(channel)
            if link is None:
                continue  # closed here; what the kernel sent before it heard is dropped
            if body:
                link.backlog.append(bytes(body))
            else:
                link.dropped = True
        return True

    def close(self) -> None:
        self.sock.close()


class ChannelLink(Link):
    """A participant's link over a channel of a :class:`SharedConnection`."""

    def __init__(self, shared: SharedConnection, channel: int, name: str, timed: bool) -> None:
        self.shared, self.channel = shared, channel
        self.path, self.sock = shared.path, shared.sock
        self.dropped = False  # the kernel closed this channel (it dropped the participant)
        self.name = name
        shared.channels[channel] = self
        self._greet(name, timed)

    @property
    def ready(self) -> bool:
        """Something is here to handle: a packet, or the news that the kernel dropped it."""
        return bool(self.backlog) or self.dropped

    def send(self, packet: bytes) -> None:
        self.shared.queue(self.channel, packet)

    def recv(self, timeout: float | None) -> bytes | None:
        """The next packet for this channel (the connection's queue sent first, so that what
        is waited for was asked), or None when ``timeout`` seconds pass without one."""
        self.shared.flush()
        while not self.backlog:
            if self.dropped:
                raise KernelStopped(f"the kernel at {self.path} dropped {self.name!r}")
            if not self.shared.read(timeout):
                return None
        return self.backlog.pop(0)

    def close(self) -> None:
        """Leave: the kernel sees this participant go, the connection's others stay."""
        if self.shared.channels.pop(self.channel, None) is None:
            return
        if not self.dropped:
            self.shared.queue(self.channel, b"")
            with contextlib.suppress(KernelStopped):  # a kernel gone: nothing to tell it
                self.shared.flush()
        if not self.shared.channels:
            self.shared.close()

