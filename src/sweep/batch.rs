//! Sweeps over whole scenes: a list of scene files, each run for every
//! generator seed of a range and every combination of chosen field values
//! (`scene::overrides` paths), as BlueSky's BATCH runs scenario files.
//! Each run is the scene with its overrides, run to its end; its record is
//! the run's key figures. Runs are numbered, so a batch shards and merges
//! as the single-encounter sweeps do ([`super::shard_indices`]).

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::scene::SceneError;
use crate::scene::overrides::Overrides;

/// Most runs in one batch.
pub const MAX_BATCH_RUNS: u64 = 1_000_000;

/// One field and the values a batch gives it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Vary {
    /// Its path (as `--set` takes it).
    pub path: String,
    /// Its values (as `--set` takes them).
    pub values: Vec<String>,
}

impl Vary {
    /// `PATH=V1|V2|…` (values separated by `|`, since RON tuples hold
    /// commas).
    pub fn parse(text: &str) -> Result<Self, String> {
        let (path, values) = text
            .split_once('=')
            .ok_or_else(|| format!("{text:?}: expected PATH=V1|V2|…"))?;
        let values: Vec<String> = values.split('|').map(|v| v.trim().to_string()).collect();
        if path.trim().is_empty() || values.iter().any(String::is_empty) {
            return Err(format!(
                "{text:?}: expected PATH=V1|V2|… with no empty value"
            ));
        }
        Ok(Vary {
            path: path.trim().to_string(),
            values,
        })
    }
}

/// A batch: which scenes, seeds and values.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Batch {
    /// The scene files, in order.
    pub scenes: Vec<PathBuf>,
    /// Every generator seed from the first to the last (inclusive), given
    /// as `--seed` (the k-th generator gets seed + k); `None`: the files'.
    pub seeds: Option<(u64, u64)>,
    /// The varied fields; every combination is run (the last varies
    /// fastest).
    pub vary: Vec<Vary>,
    /// Assignments applied to every run, before the varied ones.
    pub set: Vec<String>,
}

/// One run of a batch.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BatchRun {
    /// Its index.
    pub index: u64,
    /// Which scene (index into [`Batch::scenes`]).
    pub scene: usize,
    /// Its overrides.
    pub overrides: Overrides,
}

impl Batch {
    /// Checks the batch's shape: scenes, a seed range in order, values,
    /// at most [`MAX_BATCH_RUNS`] runs.
    pub fn validate(&self) -> Result<u64, String> {
        if self.scenes.is_empty() {
            return Err("no scene files".into());
        }
        if let Some((a, b)) = self.seeds
            && a > b
        {
            return Err(format!(
                "--seeds {a}..{b}: the first seed is above the last"
            ));
        }
        let runs = self
            .runs()
            .ok_or_else(|| format!("more than {MAX_BATCH_RUNS} runs (scenes × seeds × values)"))?;
        if runs > MAX_BATCH_RUNS {
            return Err(format!(
                "{runs} runs (scenes × seeds × values) exceeds the limit of {MAX_BATCH_RUNS}"
            ));
        }
        Ok(runs)
    }

    fn seed_count(&self) -> Option<u64> {
        self.seeds.map_or(Some(1), |(a, b)| (b - a).checked_add(1))
    }

    /// Runs in the batch (`None` on overflow).
    pub fn runs(&self) -> Option<u64> {
        let mut n = (self.scenes.len() as u64).checked_mul(self.seed_count()?)?;
        for v in &self.vary {
            n = n.checked_mul(v.values.len() as u64)?;
        }
        Some(n)
    }

    /// The run of this index (in `0..runs()`): scene slowest, then the
    /// seed, then each varied field in order.
    pub fn run(&self, index: u64) -> BatchRun {
        let mut rest = index;
        let mut picks = vec![0usize; self.vary.len()];
        for (k, v) in self.vary.iter().enumerate().rev() {
            let n = v.values.len() as u64;
            picks[k] = (rest % n) as usize;
            rest /= n;
        }
        let seeds = self.seed_count().unwrap_or(1);
        let seed = self.seeds.map(|(a, _)| a + rest % seeds);
        rest /= seeds;
        let mut set = self.set.clone();
        set.extend(
            self.vary
                .iter()
                .zip(&picks)
                .map(|(v, &p)| format!("{}={}", v.path, v.values[p])),
        );
        BatchRun {
            index,
            scene: rest as usize,
            overrides: Overrides { seed, set },
        }
    }
}

/// A run's key figures, a row of the batch's `runs.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BatchRecord {
    /// The run's index.
    pub index: u64,
    /// The scene file.
    pub scene_file: String,
    /// The seed given (`--seed`), if any.
    pub seed: Option<u64>,
    /// Its assignments, `;`-separated.
    pub set: String,
    /// Verifier collisions.
    pub collisions: usize,
    /// Tangent misses.
    pub tangent_misses: usize,
    /// Encounters.
    pub encounters: usize,
    /// The least clearance of any encounter, m (none without encounters).
    pub closest_clearance_m: Option<f64>,
    /// Losses of separation (none without a well-clear volume).
    pub losses_of_separation: Option<usize>,
    /// UAVs.
    pub uavs: usize,
    /// UAVs with a goal.
    pub goals: usize,
    /// UAVs that reached it.
    pub goals_reached: usize,
    /// Steps at the overload limit, all UAVs.
    pub saturated_steps: u64,
    /// Steps run.
    pub steps: u64,
    /// Final time, s.
    pub t_end_s: f64,
}

/// Runs one run of the batch (the scene loaded with its overrides, run to
/// its end).
pub fn run_one(batch: &Batch, index: u64) -> Result<BatchRecord, SceneError> {
    let run = batch.run(index);
    let path = &batch.scenes[run.scene];
    let scene = crate::scene::load_with(path, &run.overrides)?.scene;
    let s = crate::run::run(&scene, |_, _| {});
    let k = &s.key;
    Ok(BatchRecord {
        index,
        scene_file: path.display().to_string(),
        seed: run.overrides.seed,
        set: run.overrides.set.join(";"),
        collisions: k.collisions,
        tangent_misses: k.tangent_misses,
        encounters: k.encounters,
        closest_clearance_m: k.closest.as_ref().map(|c| c.min_clearance_m),
        losses_of_separation: k.losses_of_separation,
        uavs: k.uavs,
        goals: k.goals,
        goals_reached: k.goals_reached,
        saturated_steps: k.saturated_steps,
        steps: s.steps,
        t_end_s: s.t_end_s,
    })
}

/// The records as CSV (header first), written with the `csv` crate.
pub fn records_csv(records: &[BatchRecord]) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in records {
        w.serialize(r).expect("a record serialises");
    }
    String::from_utf8(w.into_inner().expect("in memory")).expect("UTF-8")
}

/// Reads [`records_csv`]'s output back.
pub fn parse_records_csv(text: &str) -> Result<Vec<BatchRecord>, String> {
    csv::Reader::from_reader(text.as_bytes())
        .deserialize()
        .enumerate()
        .map(|(k, r)| r.map_err(|e| format!("row {}: {e}", k + 1)))
        .collect()
}

/// Merges the records of a batch's shards: ordered by index, each run at
/// most once.
pub fn merge(parts: Vec<Vec<BatchRecord>>) -> Result<Vec<BatchRecord>, String> {
    let mut all: Vec<BatchRecord> = parts.into_iter().flatten().collect();
    all.sort_by_key(|r| r.index);
    if let Some(w) = all.windows(2).find(|w| w[0].index == w[1].index) {
        return Err(format!("run {} is in two shards", w[0].index));
    }
    Ok(all)
}

/// Collisions and clearance over some of a batch's runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunCounts {
    /// Runs.
    pub runs: u64,
    /// Runs with at least one collision.
    pub runs_colliding: u64,
    /// Their fraction.
    pub collision_rate: f64,
    /// Its 95 % Wilson interval.
    pub collision_rate_95: [f64; 2],
    /// Collisions over these runs.
    pub collisions: u64,
    /// The least clearance of any of these runs, m.
    pub closest_clearance_m: Option<f64>,
    /// The median over these runs of each run's least clearance, m.
    pub median_closest_clearance_m: Option<f64>,
}

impl RunCounts {
    /// The counts over `records`.
    pub fn of<'a>(records: impl IntoIterator<Item = &'a BatchRecord>) -> Self {
        let (mut runs, mut colliding, mut collisions) = (0u64, 0u64, 0u64);
        let mut cl: Vec<f64> = Vec::new();
        for r in records {
            runs += 1;
            colliding += u64::from(r.collisions > 0);
            collisions += r.collisions as u64;
            cl.extend(r.closest_clearance_m);
        }
        cl.sort_by(f64::total_cmp);
        let m = cl.len() / 2;
        RunCounts {
            runs,
            runs_colliding: colliding,
            collision_rate: if runs > 0 {
                colliding as f64 / runs as f64
            } else {
                0.0
            },
            collision_rate_95: super::wilson_interval(colliding, runs, 1.959_963_984_540_054),
            collisions,
            closest_clearance_m: cl.first().copied(),
            median_closest_clearance_m: match cl.len() {
                0 => None,
                n if n % 2 == 1 => Some(cl[m]),
                _ => Some(0.5 * (cl[m - 1] + cl[m])),
            },
        }
    }
}

/// A batch's figures over its runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BatchAggregate {
    /// Collisions and clearance over every run.
    #[serde(flatten)]
    pub all: RunCounts,
    /// Goals over every run, and how many were reached.
    pub goals: u64,
    /// Goals reached.
    pub goals_reached: u64,
    /// Per scene file: (file, runs, runs colliding).
    pub per_scene: Vec<(String, u64, u64)>,
    /// Per combination of assignments (`--set` and `--vary` values, every
    /// seed and scene together), in the order first run: e.g. the
    /// collision rate and clearance against a sensor's noise level with
    /// `--vary 'sensor.position_sigma_m=0|5|10'`.
    pub per_setting: Vec<SettingAggregate>,
}

/// A batch's figures over the runs of one combination of assignments.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SettingAggregate {
    /// The assignments, `;`-separated.
    pub set: String,
    /// Collisions and clearance over these runs.
    #[serde(flatten)]
    pub counts: RunCounts,
}

/// The aggregate of `records`.
pub fn aggregate(records: &[BatchRecord]) -> BatchAggregate {
    let mut per_scene: Vec<(String, u64, u64)> = Vec::new();
    for r in records {
        let hit = u64::from(r.collisions > 0);
        match per_scene.iter_mut().find(|s| s.0 == r.scene_file) {
            Some(s) => {
                s.1 += 1;
                s.2 += hit;
            }
            None => per_scene.push((r.scene_file.clone(), 1, hit)),
        }
    }
    let mut groups: Vec<(&str, Vec<&BatchRecord>)> = Vec::new();
    for r in records {
        match groups.iter_mut().find(|g| g.0 == r.set) {
            Some(g) => g.1.push(r),
            None => groups.push((&r.set, vec![r])),
        }
    }
    BatchAggregate {
        all: RunCounts::of(records),
        goals: records.iter().map(|r| r.goals as u64).sum(),
        goals_reached: records.iter().map(|r| r.goals_reached as u64).sum(),
        per_scene,
        per_setting: groups
            .into_iter()
            .map(|(set, rs)| SettingAggregate {
                set: set.to_string(),
                counts: RunCounts::of(rs),
            })
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn batch() -> Batch {
        Batch {
            scenes: vec!["a.ron".into(), "b.ron".into()],
            seeds: Some((5, 7)),
            vary: vec![
                Vary::parse("guidance.gain=Fixed(3)|Fixed(4)").unwrap(),
                Vary::parse("dt_s=0.01|0.02|0.05").unwrap(),
            ],
            set: vec!["duration_s=10".into()],
        }
    }

    #[test]
    fn every_combination_is_one_index() {
        let b = batch();
        assert_eq!(b.validate(), Ok(2 * 3 * 2 * 3));
        let mut seen = std::collections::HashSet::new();
        for i in 0..b.runs().unwrap() {
            let r = b.run(i);
            assert!(seen.insert((r.scene, r.overrides.clone())));
        }
        let r = b.run(0);
        assert_eq!(r.scene, 0);
        assert_eq!(r.overrides.seed, Some(5));
        assert_eq!(
            r.overrides.set,
            ["duration_s=10", "guidance.gain=Fixed(3)", "dt_s=0.01"]
        );
        let last = b.run(35);
        assert_eq!((last.scene, last.overrides.seed), (1, Some(7)));
        assert_eq!(last.overrides.set[2], "dt_s=0.05");
    }

    #[test]
    fn bad_batches_are_refused() {
        let mut b = batch();
        b.seeds = Some((7, 5));
        assert!(b.validate().unwrap_err().contains("above the last"));
        b.seeds = Some((0, u64::MAX));
        assert!(b.validate().unwrap_err().contains("runs"));
        b.seeds = None;
        b.scenes.clear();
        assert!(b.validate().is_err());
        for bad in ["dt_s", "=1|2", "dt_s=1||2", "dt_s="] {
            assert!(Vary::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn records_round_trip_through_csv() {
        let r = BatchRecord {
            index: 3,
            scene_file: "scenes/a, \"b\".ron".into(),
            seed: None,
            set: "uavs.0.name=\"x, y\";dt_s=0.1".into(),
            collisions: 1,
            tangent_misses: 2,
            encounters: 3,
            closest_clearance_m: Some(-0.25),
            losses_of_separation: None,
            uavs: 4,
            goals: 4,
            goals_reached: 3,
            saturated_steps: 7,
            steps: 100,
            t_end_s: 1.5,
        };
        let back = parse_records_csv(&records_csv(std::slice::from_ref(&r))).unwrap();
        assert_eq!(back, vec![r]);
    }
}
