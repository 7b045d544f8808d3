"""Print ``NAME=value`` lines (for ``env``) that put numpy and OpenBLAS on other numerical code
paths than this machine's defaults; ``make test-numerics`` runs part of the suite under them.

* ``NPY_DISABLE_CPU_FEATURES``: every CPU feature this numpy build dispatches to at run time and
  this CPU has (comma-separated), so numpy's ufuncs and sorts run their baseline kernels. Only
  dispatchable features: numpy refuses to start if told to disable a baseline one.
* ``OPENBLAS_CORETYPE``: an older x86-64 kernel set than OpenBLAS would pick, with no FMA (so
  matrix products and factorizations round differently): ``Sandybridge`` (AVX) where the CPU has
  AVX, else ``Nehalem`` (SSE4.2, numpy's x86-64 baseline). A value already in the environment is
  kept: some machines set it because OpenBLAS misbehaves on their CPU. Not set off x86-64.
"""

from __future__ import annotations

import os
import platform

try:  # numpy >= 2
    from numpy._core._multiarray_umath import __cpu_baseline__, __cpu_dispatch__, __cpu_features__
except ImportError:  # numpy 1.x
    from numpy.core._multiarray_umath import __cpu_baseline__, __cpu_dispatch__, __cpu_features__

features = [f for f in __cpu_dispatch__ if __cpu_features__.get(f) and f not in __cpu_baseline__]
print(f"NPY_DISABLE_CPU_FEATURES={','.join(features)}")
core = os.environ.get("OPENBLAS_CORETYPE")
if not core and platform.machine().lower() in ("x86_64", "amd64"):
    core = "Sandybridge" if __cpu_features__.get("AVX") else "Nehalem"
if core:
    print(f"OPENBLAS_CORETYPE={core}")
