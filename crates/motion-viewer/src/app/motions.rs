//! The three motions: which spec each needs now, queueing the changed ones on the
//! worker, and taking its results.

use std::sync::Arc;
use std::time::{Duration, Instant};

use super::ViewerApp;
use super::compute::{Done, Job, JobSpec, MotionResult};
use crate::error::ViewerError;
use crate::layers::MotionKind;

/// Per-motion state: the last result or error, and the job in flight.
#[derive(Debug, Default)]
pub struct MotionSlot {
    /// The last motion computed.
    pub result: Option<Arc<MotionResult>>,
    /// The last error, with the spec that caused it.
    pub error: Option<(JobSpec, Arc<ViewerError>)>,
    /// The spec being computed.
    pub pending: Option<JobSpec>,
}

impl ViewerApp {
    fn handle_done(&mut self, done: Done) {
        let slot = &mut self.motions[done.spec.kind.index()];
        if slot.pending.as_ref() == Some(&done.spec) {
            slot.pending = None;
        }
        match done.outcome {
            Ok(result) => {
                slot.result = Some(result);
                slot.error = None;
            }
            Err(error) => {
                slot.result = None;
                slot.error = Some((done.spec, error));
            }
        }
        self.results_version += 1;
    }

    /// Takes every finished job.
    pub(crate) fn poll_motions(&mut self) {
        while let Some(done) = self.worker.try_recv() {
            self.handle_done(done);
        }
    }

    /// The spec motion `kind` needs now.
    pub fn spec(&self, kind: MotionKind) -> JobSpec {
        let mut spec = JobSpec::new(
            kind,
            &self.settings,
            self.doc.poses.len(),
            self.doc.timestamps().is_some(),
            self.doc.version,
        );
        if kind == MotionKind::BSpline
            && let Some(job) = self.refined_job()
        {
            spec.job = Ok(job);
        }
        spec
    }

    /// Queues the shown motions whose inputs changed.
    pub(super) fn request_jobs(&mut self) {
        if self.awaiting_first_file() {
            return;
        }
        self.drop_stale_net();
        for kind in MotionKind::ALL {
            if !self.settings.layers.motion(kind) {
                continue;
            }
            let spec = self.spec(kind);
            let slot = &self.motions[kind.index()];
            let current = slot.result.as_ref().map(|r| &r.spec) == Some(&spec)
                || slot.error.as_ref().map(|e| &e.0) == Some(&spec)
                || slot.pending.as_ref() == Some(&spec);
            if current {
                continue;
            }
            let job = Job {
                spec: spec.clone(),
                poses: self.doc.poses.clone(),
                timestamps: self.doc.times.clone(),
            };
            if self.worker.submit(job) {
                self.motions[kind.index()].pending = Some(spec);
            } else {
                self.motions[kind.index()].error =
                    Some((spec, Arc::new(ViewerError::WorkerStopped)));
            }
        }
    }

    /// The motion of `kind`, if shown and computed for the current inputs or still
    /// the last one while a new one computes.
    pub fn motion(&self, kind: MotionKind) -> Option<&Arc<MotionResult>> {
        if !self.settings.layers.motion(kind) {
            return None;
        }
        self.motions[kind.index()].result.as_ref()
    }

    /// Whether motion `kind` is being computed.
    pub fn computing(&self, kind: MotionKind) -> bool {
        self.motions[kind.index()].pending.is_some()
    }

    /// The error of motion `kind` for the current inputs.
    pub fn motion_error(&self, kind: MotionKind) -> Option<&ViewerError> {
        let slot = &self.motions[kind.index()];
        let (spec, error) = slot.error.as_ref()?;
        (self.settings.layers.motion(kind) && *spec == self.spec(kind)).then_some(error.as_ref())
    }

    /// Waits until nothing is loading or computing (tests, or up to `timeout`);
    /// true when idle.
    pub fn wait_idle(&mut self, timeout: Duration) -> bool {
        let deadline = Instant::now() + timeout;
        loop {
            self.poll();
            if self.is_idle() {
                return true;
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return false;
            }
            let step = left.min(Duration::from_millis(50));
            if !self.wait_loaded(step)
                && !self.wait_overlay(step)
                && let Some(done) = self.worker.recv_timeout(step)
            {
                self.handle_done(done);
            }
        }
    }
}
