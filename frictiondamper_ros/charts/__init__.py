"""Design charts: the paper's figures and the dimensional design map, computed by the physics core.

:mod:`.figures` computes each figure's curves as numpy arrays with their metadata (pure numpy, what the CSVs and the
tests use); :mod:`.drawing` renders them with matplotlib (imported lazily, Agg backend). Importing this package needs
neither matplotlib nor ROS.
"""

from frictiondamper_ros.charts.figures import (
    DPI,
    PAPER_FIGURES,
    Curve,
    FigureData,
    Marker,
    Panel,
    design_map,
    paper_figure,
    write_csv,
)

__all__ = ["DPI", "PAPER_FIGURES", "Curve", "FigureData", "Marker", "Panel", "design_map", "paper_figure", "write_csv"]
