"""Offline analysis (no ROS): one recording through the monitor pipeline, and what the monitor reported."""

from frictiondamper_ros.analysis.diagnostics import (
    DiagnosticRecord,
    ReplaySummary,
    SquealInterval,
    partial_reason,
    read_diagnostics,
    summarise,
    write_csv,
)
from frictiondamper_ros.analysis.recording import (
    Chunk,
    NothingToAnalyseError,
    NoVibrationTopicError,
    RecordingAnalysis,
    analyse_recording,
    vibration_chunks,
    vibration_topic,
)

__all__ = [
    "Chunk",
    "DiagnosticRecord",
    "NoVibrationTopicError",
    "NothingToAnalyseError",
    "RecordingAnalysis",
    "ReplaySummary",
    "SquealInterval",
    "analyse_recording",
    "partial_reason",
    "read_diagnostics",
    "summarise",
    "vibration_chunks",
    "vibration_topic",
    "write_csv",
]
