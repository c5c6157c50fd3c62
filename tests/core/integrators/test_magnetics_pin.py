"""kernels.py pins the sha256 of magnetics_rhs.py, whose compiled code its extensions inline.

numba's cache index is keyed on the caller's own file (kernels.py): without the pin, an edit of
magnetics_rhs.py alone would leave every cached integrator running the old magnetic terms.
"""

import hashlib
import re
from pathlib import Path

from core.integrators import kernels

HERE = Path(kernels.__file__).parent


def test_kernels_pin_the_digest_of_magnetics_rhs():
    digest = hashlib.sha256((HERE / "magnetics_rhs.py").read_bytes()).hexdigest()
    pinned = re.findall(r"magnetics_rhs\.py sha256 ([0-9a-f]{64})", kernels.__doc__ or "")
    assert pinned == [digest], (f"kernels.py's docstring pins magnetics_rhs.py sha256 {pinned}, the file's is "
                                f"{digest}: update the pin so that numba recompiles the kernels")
