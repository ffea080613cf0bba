"""Squeal scenario simulator: synthetic wheel-vibration recordings with ground truth."""
