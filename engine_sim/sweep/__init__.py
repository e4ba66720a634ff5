"""Calibration studies: designs of experiments over run configurations, run on Dask.

``study.py`` reads and validates a study file and builds its variants; ``design.py``
makes the design points; ``execute.py`` runs the variants as Dask tasks
(``worker.py`` is the task) and ``table.py`` writes the study table; ``analysis.py``
computes main effects, sensitivity indices and Pareto fronts and ``report.py`` renders
them as one self-contained HTML page.
"""

from .execute import StudyOutcome, SweepError, connect, run_study
from .study import DesignPoint, Factor, Study, load_study, variant_hash
from .table import StudyTable, read_study, write_study_table

__all__ = [
    "DesignPoint",
    "Factor",
    "Study",
    "StudyOutcome",
    "StudyTable",
    "SweepError",
    "connect",
    "load_study",
    "read_study",
    "run_study",
    "variant_hash",
    "write_study_table",
]
