"""The studies' tests: lamarckctl first, so the test process computes with its arithmetic."""

# Importing lamarckctl fixes the floating-point kernels before numpy loads (portable
# arithmetic); the test modules import numpy, so it must come first, here, before any of them.
import lamarckctl  # noqa: F401
