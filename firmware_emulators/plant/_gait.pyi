from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

def fourier_derivatives(coefficients: Sequence[float] | NDArray[np.float64], cycle_phase: float,
                        order: int = 2) -> tuple[float, ...]: ...
