"""The participant protocol between the kernel and its clients.

Transport: a Unix ``SOCK_SEQPACKET`` socket, so every packet arrives whole and alone and no
framing layer is needed. A packet is one type byte followed by its body. Frames travel as fixed
24-byte records (``FRAME_RECORD``): line index, a time in integer nanoseconds of bus time, the
identifier, flags, DLC and eight data bytes. A record is packed once per frame by the kernel
and shared by all its receivers.

Client -> kernel: HELLO, OPEN, FILTER, SEND (untimed frames), YIELD (timed: the frames of a
step, then the time of the next own event), QUERY, LAG_REPORT (real time, after ENDED: what
a timed participant measured of its frames' lag, JSON), AHEAD (before its first yield: how far
after each wake, at least, its signal values hold from).
Kernel -> client: WELCOME, OPENED, DELIVER (frames), ADVANCE (timed: "bus time is now T" plus
the frames due up to T), ENDED (the run is over), ERROR, REPLY.

One process may carry several participants on one connection (packed boards): each has a
channel, a number the process chooses, and every packet on that connection, both ways, is a
BUNDLE of ``(channel, length, packet)`` entries, so that what the kernel has for the process at
one moment is one packet and one wake. A channel's first packet is its HELLO; an empty entry
closes it (the client's participant leaves, or the kernel dropped it).
See ``docs/timing-model.md`` for the sequencing rules.
"""

from __future__ import annotations

import json
import struct
from collections.abc import Iterable, Iterator, Mapping
from typing import Any

from bench.errors import ProtocolError

VERSION = 1

HELLO, WELCOME = b"H"[0], b"W"[0]
OPEN, OPENED = b"O"[0], b"P"[0]
FILTER = b"F"[0]
SEND, YIELD = b"S"[0], b"Y"[0]
DELIVER, ADVANCE = b"D"[0], b"A"[0]
ENDED, ERROR = b"X"[0], b"E"[0]
QUERY, REPLY = b"Q"[0], b"R"[0]
OPEN_SIGNAL, SIGNAL_OPENED = b"V"[0], b"v"[0]
LAG_REPORT = b"L"[0]
AHEAD = b"K"[0]  # body TIME_BODY: the lead, ns (bench/bus/server/lookahead.py)
BUNDLE = b"B"[0]

SIGNAL_LINE = 0xFFFF  # the pseudo line of I/O signal records (bench.bus.server.signals)
HORIZON_LINE = 0xFFFE  # a wake's record: its time is how far it may run ahead (server/lookahead.py)
SERIAL_BASE = 0x8000  # port indexes from here on are serial links (bench.bus.server.serial_links)
SIGNAL_VALUE = struct.Struct("<d")  # a signal record's data: the value, little-endian float64

FLAG_EXTENDED = 0x01
FLAG_REMOTE = 0x02
FLAG_ERROR = 0x04  # an error frame: the data bytes are ERROR_INFO for the port it goes to
FLAG_OWN = 0x08  # delivered back to its sender: the transmit confirmation (always sent)
# SEND: take back this port's frames of this ID that have not started (a transmit request
# reset); back to the sender, with FLAG_OWN: one such frame, taken back, never sent
FLAG_ABORT = 0x10

NO_WAKE = -1  # YIELD: no own event pending (woken only by frames, if it asked for that)
NOW = -1  # SEND release time: "as soon as the kernel reads it"

OPT_WAKE_ON_RX = 0x02  # every accepted frame wakes this (timed) participant
OPT_WAKE_ON_TX = 0x04  # each confirmation of its own frames wakes it (a transmit interrupt)

FILTER_ANY, FILTER_STD, FILTER_EXT = 0, 1, 2
# A FILTER entry with this bit set is a wake filter: of the frames a wake-on-rx port accepts,
# only those matching one of its wake filters wake the participant (none given: all do); the
# others wait in its pending records until it is woken.
FILTER_WAKE = 0x80

FRAME_RECORD = struct.Struct("<HqIBB8s")
RECORD_SIZE = FRAME_RECORD.size
# a signal record packed at once: FRAME_RECORD whose data is the value (SIGNAL_VALUE's bytes)
SIGNAL_RECORD = struct.Struct("<HqIBBd")
HELLO_BODY = struct.Struct("<HB")  # version, timed (bit 0; bit 1: HELLO_LOOKAHEAD)
HELLO_LOOKAHEAD = 0x02  # a timed participant that takes a horizon with each wake
WELCOME_BODY = struct.Struct("<Bqd")  # clock (0 virtual, 1 realtime), now_ns, wall t0
OPEN_BODY = struct.Struct("<B")  # options
OPENED_BODY = struct.Struct("<HIH")  # line index, bitrate, tx queue length
OPEN_SIGNAL_BODY = struct.Struct("<B")  # 1: subscribe, 2: publish, 3: both
SIGNAL_OPENED_BODY = struct.Struct("<H")  # signal index
FILTER_HEAD = struct.Struct("<HB")  # line index, flags (FILTER_ACCEPT_ALL ...)
FILTER_ACCEPT_ALL = 0x01  # every frame (the entries do not filter)
FILTER_SET_WAKE_ON_TX = 0x02  # the port's OPT_WAKE_ON_TX becomes FILTER_WAKE_ON_TX's bit
FILTER_WAKE_ON_TX = 0x04  # (a board model asks for confirmations only while it needs them)
FILTER_SELF_ACK = 0x08  # it acknowledges its own frames (a controller in external loopback)
FILTER_SILENT = 0x10  # it acknowledges nothing (a controller in silent or internal loopback mode)
FILTER_ONE_SHOT = 0x20  # its frames are sent once: one that fails or is outbid is confirmed aborted
# only the entries marked FILTER_WAKE wake it, none marked: no frame does (a board model whose
# objects without receive interrupts must not wake it; without this bit, none marked: all do)
FILTER_WAKE_LISTED = 0x40
FILTER_ENTRY = struct.Struct("<IIB")  # can_id, can_mask, FILTER_ANY/STD/EXT
TIME_BODY = struct.Struct("<q")
ERROR_INFO = struct.Struct("<HHBB2x")  # TEC, REC, state (0 active, 1 passive, 2 bus-off), kind
ERROR_ACK, ERROR_BIT, ERROR_RECOVERED = 0, 1, 2

MAX_RECORDS_PER_PACKET = 4096
SOCKET_BUFFER = 4 * 1024 * 1024
BUNDLE_ENTRY = struct.Struct("<HI")  # channel, length of the packet that follows
MAX_ONE = 1 + TIME_BODY.size + MAX_RECORDS_PER_PACKET * RECORD_SIZE  # the longest plain packet
MAX_PACKET = 1 + BUNDLE_ENTRY.size + MAX_ONE  # a BUNDLE holds at least one of them


Record = tuple[int, int, int, int, int, bytes]  # line, time_ns, can_id, flags, dlc, data


def pack_record(line: int, time_ns: int, can_id: int, flags: int, dlc: int, data: bytes) -> bytes:
    return FRAME_RECORD.pack(line, time_ns, can_id, flags, dlc, data)


def iter_records(body: memoryview | bytes) -> Iterator[Record]:
    """The frame records of a packet body; a body that is not whole records is malformed."""
    if len(body) % RECORD_SIZE:
        raise ProtocolError(f"frame records: {len(body)} bytes is not a multiple of {RECORD_SIZE}")
    return FRAME_RECORD.iter_unpack(body)


def chunks(records: list[bytes]) -> Iterable[bytes]:
    """Join records into packet bodies of at most MAX_RECORDS_PER_PACKET records each."""
    for start in range(0, len(records), MAX_RECORDS_PER_PACKET):
        yield b"".join(records[start : start + MAX_RECORDS_PER_PACKET])


def bundles(entries: list[bytes]) -> Iterable[bytes]:
    """Join BUNDLE entries into as few packet bodies as fit in MAX_PACKET."""
    body: list[bytes] = []
    size = 1
    for entry in entries:
        if body and size + len(entry) > MAX_PACKET:
            yield b"".join(body)
            body, size = [], 1
        body.append(entry)
        size += len(entry)
    if body:
        yield b"".join(body)


def iter_bundle(body: memoryview) -> Iterator[tuple[int, memoryview]]:
    """The ``(channel, packet)`` entries of a BUNDLE body; an empty packet closes its channel."""
    at, end = 0, len(body)
    while at < end:
        if end - at < BUNDLE_ENTRY.size:
            raise ProtocolError("BUNDLE: a truncated entry header")
        channel, length = BUNDLE_ENTRY.unpack_from(body, at)
        at += BUNDLE_ENTRY.size
        if length > end - at:
            raise ProtocolError(f"BUNDLE: an entry of {length} bytes, {end - at} left")
        yield channel, body[at : at + length]
        at += length


def timed_packet(kind: int, time_ns: int, body: bytes = b"") -> bytes:
    return bytes((kind,)) + TIME_BODY.pack(time_ns) + body


def split_timed(body: memoryview) -> tuple[int, memoryview]:
    if len(body) < TIME_BODY.size:
        raise ProtocolError("packet too short for its time field")
    return TIME_BODY.unpack_from(body)[0], body[TIME_BODY.size :]


def ended_reason(packet: bytes) -> str:
    """Why the kernel ended the run, from an ENDED packet (type, bus time, reason)."""
    return packet[1 + TIME_BODY.size :].decode(errors="replace") or "run ended"


def json_packet(kind: int, payload: Mapping[str, Any]) -> bytes:
    return bytes((kind,)) + json.dumps(payload, sort_keys=True).encode()


def parse_json(body: memoryview) -> dict[str, Any]:
    try:
        value = json.loads(bytes(body).decode())
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ProtocolError(f"malformed JSON body: {exc}") from exc
    except RecursionError:  # a body nested deeper than the interpreter's stack
        raise ProtocolError("JSON body nests too deep") from None
    if not isinstance(value, dict):
        raise ProtocolError("JSON body is not an object")
    return value


def decode_text(body: memoryview, what: str) -> str:
    try:
        text = bytes(body).decode()
    except UnicodeDecodeError as exc:
        raise ProtocolError(f"{what} is not UTF-8") from exc
    if not text or len(text) > 200 or not text.isprintable():
        raise ProtocolError(f"{what} must be 1..200 printable characters")
    return text


def unpack(layout: struct.Struct, body: memoryview, what: str) -> tuple[Any, ...]:
    if len(body) < layout.size:
        raise ProtocolError(f"{what}: {len(body)} bytes, expected at least {layout.size}")
    return layout.unpack_from(body)
