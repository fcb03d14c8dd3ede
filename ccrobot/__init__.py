"""ccrobot: model-based control of redundantly actuated closed-chain robots."""

from __future__ import annotations

__version__ = "0.1.0"

from ccrobot.errors import CcrobotError  # noqa: E402

__all__ = ["CcrobotError", "__version__"]
