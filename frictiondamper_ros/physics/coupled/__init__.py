"""Coupled wheel + ring damper (placeholder docstring, completed below)."""
