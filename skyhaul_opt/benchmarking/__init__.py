"""Benchmark runs over a suite (``skyhaul bench gap|sim``): tasks, resumable results, reports.

Data flow: suite folder (:mod:`skyhaul_opt.suites`) -> one task per instance (:mod:`.gap`,
:mod:`.sim`; every configuration goes through the verifier) -> :mod:`.runner` (process pool,
progress and ETA) -> :mod:`.results_file` (rows appended per task, so an interrupted run
resumes) -> :mod:`.gap_report`, :mod:`.sim_report` (Markdown and PNG plots).
"""
