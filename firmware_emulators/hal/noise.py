"""A board's seeded noise: one generator for Python and C firmware.

The board model draws a C board's ADC noise from its own Mersenne Twister
(``c_board/src/model_random.c``), the one CPython's ``random`` module runs, seeded as
``random.Random(f"{seed}:{name}")`` seeds it. A Python board's ``rng`` is that generator behind
:class:`random.Random`'s methods (``uniform``, ``randrange``, ``randbytes`` and the rest are
random.Random's own, on its ``random()`` and ``getrandbits()``), so the two kinds of firmware
draw the same stream, value for value, and a node's noise stays the same when its firmware
moves from Python to C. :func:`seed_key` is how both are seeded (the C board's ``--seed-key``).
"""

from __future__ import annotations

import hashlib
import random

from firmware_emulators.hal import _model


def seed_key(text: str) -> bytes:
    """The 32-bit words ``random.seed(text)`` seeds the generator with (version 2: the text and
    its SHA-512 as one big-endian integer), least significant first, as little-endian bytes."""
    raw = text.encode()
    number = int.from_bytes(raw + hashlib.sha512(raw).digest(), "big")
    words = max(1, -(-number.bit_length() // 32))
    return number.to_bytes(4 * words, "little")


class BoardRandom(random.Random):
    """``random.Random(text)``'s stream, drawn from the board model's generator."""

    def __init__(self, text: str) -> None:
        self._model = _model.Random(seed_key(text))
        super().__init__(text)

    def seed(self, a: object = None, version: int = 2) -> None:
        """Seeded once, from the board's text; random.Random's __init__ calls this."""
        if not isinstance(a, str):
            raise TypeError("a board's generator is seeded from its text only")
        self._model = _model.Random(seed_key(a))
        self.gauss_next = None

    def random(self) -> float:
        return self._model.random()

    def getrandbits(self, k: int) -> int:
        """CPython's: 32-bit words from the least significant, the last one's top bits."""
        if k < 0:
            raise ValueError("number of bits must be non-negative")
        value, shift = 0, 0
        while k > 0:
            word = self._model.u32()
            if k < 32:
                word >>= 32 - k
            value |= word << shift
            shift, k = shift + 32, k - 32
        return value

    def gauss(self, mu: float = 0.0, sigma: float = 1.0) -> float:
        return self._model.gauss(mu, sigma)

    def adc_code(self, volts: float, noise_v: float) -> int:
        """A conversion of ``volts`` with ``noise_v`` volts rms of noise (the model's)."""
        return self._model.adc_code(volts, noise_v)
