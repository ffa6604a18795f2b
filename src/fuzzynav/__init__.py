"""fuzzynav: fuzzy-logic navigation of multiple mobile robots (Zhao & Lee, 2017)."""

from __future__ import annotations

__version__ = "0.1.0"
