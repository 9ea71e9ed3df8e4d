"""numba's threading layer for the pipeline's parallel kernels (import before the first one).

A parallel region per stage under the OpenMP layer cost up to 10 ms when the other core was
busy (llvmpipe's threads, a test run); the workqueue layer does not spin. A user's
NUMBA_THREADING_LAYER wins. Every parallel kernel writes disjoint outputs per iteration, so
results do not depend on the layer or the number of threads.
"""

from __future__ import annotations

import os

import numba

if "NUMBA_THREADING_LAYER" not in os.environ:
    numba.config.THREADING_LAYER = "workqueue"  # type: ignore[attr-defined]
