"""The skill engine's parameter grounding is :mod:`skiros2_common.core.grounding`: one algorithm for the engine
and the world-model client. This module keeps the engine's import path."""

from skiros2_common.core.grounding import (  # noqa: F401 - re-exported
    GroundingError,
    candidate_tables,
    ground,
    ground_first,
    missing_required,
    stale_inferred,
)
