"""Design charts: the paper's figures, the dimensional design map, reports, computed by the physics core.

:mod:`.figure_data` is what a chart is (curves as numpy arrays with their metadata: what the CSVs and the tests
use); :mod:`.figures` (the paper's figures), :mod:`.design_map`, :mod:`.report` (a monitor output's charts),
:mod:`.suppression` and :mod:`.fleet` build them; :mod:`.drawing` renders them with matplotlib (imported lazily, Agg
backend). Importing this package needs neither matplotlib nor ROS.
"""

from frictiondamper_ros.charts.design_map import design_map
from frictiondamper_ros.charts.figure_data import DPI, Curve, FigureData, Marker, Panel, write_figure_csv
from frictiondamper_ros.charts.figures import PAPER_FIGURES, paper_figure

__all__ = [
    "DPI",
    "PAPER_FIGURES",
    "Curve",
    "FigureData",
    "Marker",
    "Panel",
    "design_map",
    "paper_figure",
    "write_figure_csv",
]
