"""Benchmarks of the exact checker and planners (logic here; scripts/ and the CLI are thin wrappers)."""

__all__ = ["segments"]
