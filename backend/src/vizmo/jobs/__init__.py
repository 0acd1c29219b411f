"""Planner jobs: a pure function (:func:`vizmo.jobs.run.run_spec`) run in a process of its own
(:mod:`vizmo.jobs.process`), by a local pool or Celery workers (:mod:`vizmo.jobs.runners`,
:mod:`vizmo.jobs.celery_app`), and the API's side (:mod:`vizmo.jobs.manager`).

Nothing is imported here: a job's process imports this package first, and starts its
heartbeat before the planning code loads (:mod:`vizmo.jobs.child`)."""
