"""Tests asked for by mutation testing (mutmut) of the modules that decide correctness.

Each test kills surviving mutants with an independent computation: a hand formula, a finite
difference, an identity or a published value.
"""

from __future__ import annotations
