"""check_batch: many grasps at once. The float filter runs in vectorised kernels (numba, or numpy as the
fallback and reference); each row it cannot decide goes to the exact scalar decision."""

from closure.batch.driver import INVALID, check_batch, plain_float

__all__ = ["INVALID", "check_batch", "plain_float"]
