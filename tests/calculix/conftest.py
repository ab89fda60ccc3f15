"""CalculiX tests run the real ccx; they are skipped (with the reason) where it is missing."""

from __future__ import annotations

import shutil

import pytest

needs_ccx = pytest.mark.skipif(shutil.which("ccx") is None,
                               reason="CalculiX ccx not installed (apt-get install calculix-ccx)")
