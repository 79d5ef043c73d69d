"""CAN fault confinement (ISO 11898-1): the transmit and receive error counters.

* transmitter error: TEC += 8; receiver error: REC += 1; successful transmission: TEC -= 1;
  successful reception: REC -= 1 (from above 127 it drops to between 119 and 127: 127 here);
* an error-passive transmitter's ACK error (nobody acknowledged) does not raise TEC, so a lone
  node stays error-passive and never goes bus-off for lack of listeners;
* error-active while both counters are below 128, error-passive from 128, bus-off when
  TEC > 255; a bus-off node recovers (both counters 0, error-active) after it has seen 128
  occurrences of 11 consecutive recessive bits.
"""

from __future__ import annotations

from enum import Enum

BUS_OFF_RECOVERY = 128  # occurrences of 11 recessive bits


class ErrorState(Enum):
    ACTIVE = "error-active"
    PASSIVE = "error-passive"
    BUS_OFF = "bus-off"


STATE_CODES = {ErrorState.ACTIVE: 0, ErrorState.PASSIVE: 1, ErrorState.BUS_OFF: 2}
STATES_BY_CODE = {code: state for state, code in STATE_CODES.items()}


class ErrorCounters:
    def __init__(self) -> None:
        self.tec = 0
        self.rec = 0
        self._recessive_runs = 0

    @property
    def state(self) -> ErrorState:
        if self.tec > 255:
            return ErrorState.BUS_OFF
        if self.tec >= 128 or self.rec >= 128:
            return ErrorState.PASSIVE
        return ErrorState.ACTIVE

    def transmit_error(self, ack_error: bool = False) -> ErrorState:
        if self.state is ErrorState.BUS_OFF:
            return self.state
        if not (ack_error and self.state is ErrorState.PASSIVE):
            self.tec += 8
            if self.tec > 255:
                self._recessive_runs = 0
        return self.state

    def transmit_ok(self) -> None:
        if self.tec and self.state is not ErrorState.BUS_OFF:
            self.tec -= 1

    def receive_error(self) -> None:
        if self.state is not ErrorState.BUS_OFF:
            self.rec = min(self.rec + 1, 255)

    def receive_ok(self) -> None:
        if self.rec > 127:
            self.rec = 127
        elif self.rec:
            self.rec -= 1

    @property
    def runs_to_recovery(self) -> int:
        """Occurrences of 11 recessive bits still needed to leave bus-off."""
        return BUS_OFF_RECOVERY - self._recessive_runs

    def recessive_runs(self, count: int) -> ErrorState:
        """``count`` more occurrences of 11 recessive bits seen on the bus."""
        if self.state is ErrorState.BUS_OFF:
            self._recessive_runs += count
            if self._recessive_runs >= BUS_OFF_RECOVERY:
                self.tec = self.rec = 0
                self._recessive_runs = 0
        return self.state
