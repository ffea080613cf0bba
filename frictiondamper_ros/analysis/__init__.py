"""Offline analysis (no ROS): one recording through the monitor pipeline, and what the monitor reported."""

from frictiondamper_ros.analysis.diagnostics import (
    DiagnosticRecord,
    ReplaySummary,
    SquealInterval,
    read_diagnostics,
    summarise,
    write_csv,
)
from frictiondamper_ros.analysis.recording import Chunk, RecordingAnalysis, analyse_recording, vibration_chunks

__all__ = [
    "Chunk",
    "DiagnosticRecord",
    "RecordingAnalysis",
    "ReplaySummary",
    "SquealInterval",
    "analyse_recording",
    "read_diagnostics",
    "summarise",
    "vibration_chunks",
    "write_csv",
]
