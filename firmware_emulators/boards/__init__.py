"""Board models: the TI TMS320F28335 and F28379D, their peripheral sets, and the Board that
firmware runs on."""

from firmware_emulators.boards.board import Board
from firmware_emulators.boards.spec import BOARDS, F28335, F28379D, BoardSpec, PeripheralError

__all__ = ["BOARDS", "F28335", "F28379D", "Board", "BoardSpec", "PeripheralError"]
