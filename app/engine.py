"""The job engine: Dask distributed, with the database as the source of truth.

The service writes a job row (queued) before it submits ``tasks.run_job(job_id)``.
Dask reschedules a task whose worker dies (up to ``distributed.scheduler.allowed-failures``
times), which is how a killed worker becomes ``attempts = 2``. On start the engine
resubmits every queued or running row, which is how a restart of the whole service
loses nothing. Futures are only handles: nothing the engine keeps in memory is needed
to recover.
"""
from __future__ import annotations

import logging
import os
import threading

from sqlalchemy import select, update

from .db import ACTIVE_STATES, Job, sessions, utcnow
from .settings import Settings
from .tasks import run_job

log = logging.getLogger("humanvib.engine")


def task_key(job_id: str) -> str:
    return f"humanvib-job-{job_id}"


class JobEngine:
    def __init__(self, settings: Settings):
        self.settings = settings
        self.url = settings.resolved_database_url
        self.Session = sessions(self.url)
        self.cluster = None
        self.client = None
        self._futures: dict[str, object] = {}
        self._lock = threading.Lock()

    # ---------------------------------------------------------------- life
    def start(self) -> None:
        from distributed import Client, LocalCluster

        # Workers find the database through their environment, never through task arguments.
        os.environ["HUMANVIB_DATABASE_URL"] = self.url
        if self.settings.dask_address:
            self.client = Client(self.settings.dask_address, timeout="30s")
        else:
            self.cluster = LocalCluster(n_workers=self.settings.n_workers, threads_per_worker=1,
                                        processes=True, dashboard_address=None, scheduler_port=0,
                                        silence_logs=logging.WARNING)
            self.client = Client(self.cluster)
        self.resume()

    def close(self) -> None:
        if self.client is not None:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()
        self.client = self.cluster = None

    def resume(self) -> int:
        """Submit every queued or running job, oldest first; returns how many."""
        with self.Session() as s:
            ids = s.scalars(select(Job.id).where(Job.state.in_(ACTIVE_STATES))
                            .order_by(Job.created_at)).all()
        for job_id in ids:
            self.submit(job_id)
        if ids:
            log.warning("resumed %d queued/running job(s)", len(ids))
        return len(ids)

    # ---------------------------------------------------------------- jobs
    def submit(self, job_id: str) -> None:
        future = self.client.submit(run_job, job_id, key=task_key(job_id), pure=False)
        with self._lock:
            self._futures[job_id] = future
        future.add_done_callback(self._done)

    def cancel(self, job_id: str) -> None:
        with self._lock:
            future = self._futures.pop(job_id, None)
        if future is not None:
            future.cancel()

    def _done(self, future) -> None:
        job_id = future.key.removeprefix("humanvib-job-")
        with self._lock:
            if self._futures.get(job_id) is future:
                del self._futures[job_id]
        if future.status != "error":
            return
        # The task itself records every failure of the job function, so an error here means
        # Dask gave up on it (e.g. its workers kept dying): record that, unless it already ended.
        try:
            exc = future.exception()
        except Exception as e:                         # noqa: BLE001
            exc = e
        with self.Session.begin() as s:
            s.execute(update(Job).where(Job.id == job_id, Job.state.in_(ACTIVE_STATES)).values(
                state="failed", finished_at=utcnow(),
                error=f"the job engine gave up: {type(exc).__name__}: {exc}"))

    # -------------------------------------------------------------- health
    def ping(self, timeout_s: float = 5.0) -> int:
        """Number of workers connected to the scheduler (raises if it is unreachable)."""
        if self.client is None:
            raise RuntimeError("the job engine is not started")
        info = self.client.scheduler_info()
        return len(info.get("workers", {}))
