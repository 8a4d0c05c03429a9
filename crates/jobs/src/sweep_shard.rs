//! Shards of `absrp-sweep run` and their merge. A shard directory holds `designs.cbor` (the
//! results of its designs, and the trajectories of its best ones, losslessly: CBOR keeps
//! every f64 bit, the −∞ payload fraction of an unclosed design included) and `shard.json`,
//! written last.

use crate::shard::ShardInfo;
use crate::JobError;
use absrp_sizing::sweep::DesignResult;
use absrp_traj::sim::{EventRecord, Sample, State, Trajectory};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Kind of a sweep shard directory's `shard.json`.
pub const SWEEP_SHARD: &str = "absrp.sweep.shard";
/// The shard's results.
const DESIGNS_FILE: &str = "designs.cbor";

/// A kept trajectory as stored (the state vector as a list).
#[derive(Serialize, Deserialize)]
struct StoredTrajectory {
    samples: Vec<Sample>,
    events: Vec<EventRecord>,
    final_state: Vec<f64>,
    final_time_s: f64,
    steps: usize,
    rejected: usize,
}

#[derive(Serialize, Deserialize)]
struct StoredDesign {
    result: DesignResult,
    trajectory: Option<StoredTrajectory>,
}

impl StoredDesign {
    fn new(r: &DesignResult) -> Self {
        Self {
            result: r.clone(),
            trajectory: r.trajectory.as_ref().map(|t| StoredTrajectory {
                samples: t.samples.clone(),
                events: t.events.clone(),
                final_state: t.final_state.iter().copied().collect(),
                final_time_s: t.final_time_s,
                steps: t.steps,
                rejected: t.rejected,
            }),
        }
    }

    fn into_result(self) -> Result<DesignResult, String> {
        let mut r = self.result;
        r.trajectory = match self.trajectory {
            None => None,
            Some(t) => {
                if t.final_state.len() != absrp_traj::sim::NS {
                    return Err(format!(
                        "design {}: a trajectory state of {} values, expected {}",
                        r.index,
                        t.final_state.len(),
                        absrp_traj::sim::NS
                    ));
                }
                Some(Trajectory {
                    samples: t.samples,
                    events: t.events,
                    final_state: State::from_column_slice(&t.final_state),
                    final_time_s: t.final_time_s,
                    steps: t.steps,
                    rejected: t.rejected,
                })
            }
        };
        Ok(r)
    }
}

/// Write a shard's designs into `dir` as `designs.cbor`.
pub(crate) fn write_designs(dir: &Path, results: &[DesignResult]) -> Result<(), JobError> {
    let stored: Vec<StoredDesign> = results.iter().map(StoredDesign::new).collect();
    let mut cbor = Vec::new();
    ciborium::into_writer(&stored, &mut cbor)
        .map_err(|e| JobError::failed(format!("cannot encode the shard's designs: {e}")))?;
    crate::write_file(&dir.join(DESIGNS_FILE), &cbor)
}

/// The designs of verified shards, in order, each shard's checked against its `shard.json`.
pub(crate) fn read_designs(
    shards: &[(PathBuf, ShardInfo)],
    total: usize,
) -> Result<Vec<DesignResult>, JobError> {
    let mut results = Vec::with_capacity(total);
    for (d, s) in shards {
        let p = d.join(DESIGNS_FILE);
        let bytes = std::fs::read(&p)
            .map_err(|e| JobError::input(format!("cannot read {}: {e}", p.display())))?;
        let stored: Vec<StoredDesign> = ciborium::from_reader(bytes.as_slice())
            .map_err(|e| JobError::input(format!("{}: corrupt shard results: {e}", p.display())))?;
        let got: Vec<usize> = stored.iter().map(|d| d.result.index).collect();
        if got != s.covers {
            return Err(JobError::input(format!(
                "{}: holds designs {got:?}, its shard.json says {:?}",
                p.display(),
                s.covers
            )));
        }
        for d in stored {
            results.push(
                d.into_result()
                    .map_err(|e| JobError::input(format!("{}: {e}", p.display())))?,
            );
        }
    }
    Ok(results)
}
