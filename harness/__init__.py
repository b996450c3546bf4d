"""The machinery every chapter shares.

Experiment specs and profiles (:mod:`harness.config`), seeded jobs (:mod:`harness.jobs`), the record
store (:mod:`harness.records`), executors (:mod:`harness.executors`), aggregation with rliable
(:mod:`harness.aggregate`), plot style (:mod:`harness.plotting`), reports (:mod:`harness.report`)
and the command line (``python -m harness``).
"""

__version__ = "0.1.0"
