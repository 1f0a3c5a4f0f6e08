//! Output files (SPEC §12): `timeseries.csv`, streamed row by row, and
//! `summary.json`. Files are written under a temporary name and renamed only when
//! complete, so a failed run never leaves a half-written file under a final name.

use crate::closed_loop::Snapshot;
use crate::metrics::Summary;
use crate::simulation::Recorder;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// The `timeseries.csv` header for `n` followers (SPEC §12).
pub fn timeseries_header(n: usize) -> Vec<String> {
    let mut h: Vec<String> = ["t", "ref_x", "ref_y", "ref_theta", "ref_v", "ref_omega"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    for r in 0..=n {
        for q in ["x", "y", "theta", "v", "omega"] {
            h.push(format!("r{r}_{q}"));
        }
    }
    for r in 1..=n {
        for q in ["xhat", "yhat", "thetahat", "vhat"] {
            h.push(format!("r{r}_{q}"));
        }
    }
    if n > 0 {
        h.push("E".to_owned());
    }
    h
}

/// Streams `timeseries.csv` rows to any writer.
pub struct TimeseriesWriter<W: Write> {
    csv: csv::Writer<W>,
    number: ryu::Buffer,
}

impl<W: Write> TimeseriesWriter<W> {
    /// Writes the header for `followers` followers.
    pub fn new(out: W, followers: usize) -> io::Result<Self> {
        let mut csv = csv::Writer::from_writer(out);
        csv.write_record(timeseries_header(followers))
            .map_err(io::Error::other)?;
        Ok(Self {
            csv,
            number: ryu::Buffer::new(),
        })
    }

    fn field(&mut self, x: f64) -> io::Result<()> {
        self.csv
            .write_field(self.number.format(x))
            .map_err(io::Error::other)
    }

    /// Flushes and returns the writer.
    pub fn finish(self) -> io::Result<W> {
        self.csv
            .into_inner()
            .map_err(|e| io::Error::other(e.to_string()))
    }
}

impl<W: Write> Recorder for TimeseriesWriter<W> {
    fn record(&mut self, s: &Snapshot, formation_error: f64) -> io::Result<()> {
        let c = s.commands;
        let r = s.reference_pose();
        for x in [s.t, r.x, r.y, r.theta, c.reference.v, c.reference.omega] {
            self.field(x)?;
        }
        let l = s.leader_pose();
        for x in [l.x, l.y, l.theta, c.leader.v, c.leader.omega] {
            self.field(x)?;
        }
        for i in 0..s.followers() {
            let p = s.follower_pose(i);
            let tw = c.followers[i];
            for x in [p.x, p.y, p.theta, tw.v, tw.omega] {
                self.field(x)?;
            }
        }
        for i in 0..s.followers() {
            let e = s.estimate(i);
            for x in [e.pose.x, e.pose.y, e.pose.theta, e.speed] {
                self.field(x)?;
            }
        }
        if s.followers() > 0 {
            self.field(formation_error)?;
        }
        self.csv
            .write_record(None::<&[u8]>)
            .map_err(io::Error::other)
    }
}

/// A file being written under a temporary name beside its final one; removed on
/// drop unless [`commit`](Self::commit)ted.
pub struct PendingFile {
    temporary: PathBuf,
    target: PathBuf,
    committed: bool,
}

impl PendingFile {
    /// Creates `.<name>.partial` in `dir`, for `dir/<name>`.
    pub fn create(dir: &Path, name: &str) -> io::Result<(Self, File)> {
        let temporary = dir.join(format!(".{name}.partial"));
        let file = File::create(&temporary)?;
        Ok((
            Self {
                temporary,
                target: dir.join(name),
                committed: false,
            },
            file,
        ))
    }

    /// Renames the file to its final name.
    pub fn commit(mut self) -> io::Result<PathBuf> {
        std::fs::rename(&self.temporary, &self.target)?;
        self.committed = true;
        Ok(self.target.clone())
    }
}

impl Drop for PendingFile {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(&self.temporary);
        }
    }
}

/// Writes `dir/name` whole or not at all: under a temporary name first, renamed
/// once complete. Returns the final path.
pub fn write_file(dir: &Path, name: &str, contents: &[u8]) -> io::Result<PathBuf> {
    let (pending, mut file) = PendingFile::create(dir, name)?;
    file.write_all(contents)?;
    file.sync_all()?;
    pending.commit()
}

/// Writes `summary.json` to any writer, pretty-printed.
pub fn write_summary(out: impl Write, summary: &Summary) -> io::Result<()> {
    let mut out = out;
    serde_json::to_writer_pretty(&mut out, summary).map_err(io::Error::other)?;
    writeln!(out)
}

/// A run's output folder: the time series while it runs, then the summary; both
/// appear under their final names only once the run has finished.
pub struct RunOutput {
    timeseries: TimeseriesWriter<File>,
    pending: PendingFile,
    dir: PathBuf,
}

impl RunOutput {
    /// Creates `dir` (and its parents) and starts `timeseries.csv` there.
    pub fn create(dir: &Path, followers: usize) -> io::Result<Self> {
        std::fs::create_dir_all(dir)?;
        let (pending, file) = PendingFile::create(dir, "timeseries.csv")?;
        let timeseries = TimeseriesWriter::new(file, followers)?;
        Ok(Self {
            timeseries,
            pending,
            dir: dir.to_owned(),
        })
    }

    /// The recorder for the time series.
    pub fn recorder(&mut self) -> &mut dyn Recorder {
        &mut self.timeseries
    }

    /// Writes the summary and a copy of the scenario file as run
    /// (`scenario.toml`, so that the folder can be drawn or compared later), and
    /// moves all three to their final names; returns the paths of the time series
    /// and the summary.
    pub fn finish(self, summary: &Summary, scenario_toml: &str) -> io::Result<[PathBuf; 2]> {
        self.timeseries.finish()?.sync_all()?;
        let (json, file) = PendingFile::create(&self.dir, "summary.json")?;
        let mut out = BufWriter::new(file);
        write_summary(&mut out, summary)?;
        out.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        let csv = self.pending.commit()?;
        let json = json.commit()?;
        write_file(&self.dir, "scenario.toml", scenario_toml.as_bytes())?;
        Ok([csv, json])
    }
}
