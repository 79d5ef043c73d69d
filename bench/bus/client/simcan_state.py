"""The bus state both simcan buses report: the kernel models the node's error confinement (its
ports' counters), not the observer's, so a simcan bus is always error-active."""

from __future__ import annotations

import can


class ActiveOnly(can.BusABC):
    """The bus state of both simcan buses: the kernel's error confinement is the node's, not
    the observer's, so a simcan bus is always ACTIVE and refuses any other state."""

    @property
    def state(self) -> can.BusState:
        return can.BusState.ACTIVE

    @state.setter
    def state(self, new_state: can.BusState) -> None:
        if new_state is not can.BusState.ACTIVE:
            raise can.CanOperationError("simcan: only the ACTIVE state is modelled")
