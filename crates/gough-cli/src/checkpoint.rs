//! `--checkpoint FILE` / `--resume FILE`: saving a run's state and continuing from it.
//!
//! A checkpoint is a JSON document (`schema` `gough-checkpoint`, `version`) holding the
//! options that decide the output (`inputs`, compared on resume), the partial output file
//! (its temporary path and its length at the time, for pavings) and the search state. It is
//! written atomically (temporary file + rename), every `--checkpoint-every` seconds and on
//! SIGINT / SIGTERM, and removed when the run finishes. The searches are deterministic, so a
//! run continued from a checkpoint gives the uninterrupted run's output.

use crate::common::bad;
use anyhow::{Context, Result};
use clap::Args;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The `schema` of a checkpoint document.
pub const SCHEMA: &str = "gough-checkpoint";
/// The `version` of the format written here (older or newer ones are refused).
pub const VERSION: u32 = 1;

/// Checkpoint options of the resumable commands.
#[derive(Args, Clone, Debug)]
pub struct CheckpointArgs {
    /// Save the search state to FILE (atomically) every --checkpoint-every seconds and on
    /// SIGINT / SIGTERM (then exit code 3); removed when the run finishes. Certified methods only.
    #[arg(long, value_name = "FILE")]
    pub checkpoint: Option<PathBuf>,
    /// Seconds between checkpoints.
    #[arg(long, value_name = "SECONDS", default_value_t = 30.0)]
    pub checkpoint_every: f64,
    /// Continue the run saved in FILE (give the original command's other options; they are
    /// compared). Checkpoints then go on to --checkpoint, or to FILE. A missing FILE starts over.
    #[arg(long, value_name = "FILE")]
    pub resume: Option<PathBuf>,
}

impl CheckpointArgs {
    /// Whether a checkpoint flag was given.
    pub fn enabled(&self) -> bool {
        self.checkpoint.is_some() || self.resume.is_some()
    }
}

/// The temporary output file of a paving, as it was when the checkpoint was taken.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PartialOutput {
    /// Where the boxes go until the run finishes (then renamed to the output path).
    pub temp: PathBuf,
    /// Its length (bytes) at the checkpoint: later bytes are dropped on resume.
    pub len: u64,
    /// No box was written yet (JSON separators).
    pub first: bool,
}

/// A checkpoint document.
#[derive(Debug, Serialize, Deserialize)]
pub struct Document<S> {
    pub schema: String,
    pub version: u32,
    /// `workspace`, `singularity` or `msfs`.
    pub command: String,
    /// Checkpoints written so far by this run and the runs it continues.
    pub sequence: u64,
    /// The options that decide the output, by flag.
    pub inputs: BTreeMap<String, Value>,
    pub output: Option<PartialOutput>,
    /// `None`: nothing computed yet (a resume starts over).
    pub state: Option<S>,
}

/// The options of a run, by flag name, as compared on resume.
#[derive(Default)]
pub struct Inputs(pub BTreeMap<String, Value>);

impl Inputs {
    pub fn set(&mut self, flag: &str, v: impl Serialize) -> &mut Self {
        self.0.insert(
            flag.to_string(),
            serde_json::to_value(v).expect("options serialise"),
        );
        self
    }
}

impl Inputs {
    /// The robot, orientation and region options, and the robot and region they gave.
    pub fn model(m: &gough_robot::Model, a: &crate::common::ModelArgs) -> Self {
        let mut i = Self::default();
        i.set("--robot", &a.robot)
            .set("robot", m.robot())
            .set("--rotation-matrix", &a.rotation_matrix)
            .set("--quaternion", &a.quaternion)
            .set("--euler", &a.euler)
            .set("--euler-convention", &a.euler_convention)
            .set("--euler-range", &a.euler_range)
            .set("--tilt-max", a.tilt_max)
            .set("--torsion", &a.torsion)
            .set("--region", &a.region)
            .set("region", gough_robot::model::region_of(m.region()));
        i
    }
}

/// Reads `--resume FILE` (when given) and makes the saver of a run with `inputs`.
pub fn start<S: DeserializeOwned>(
    ck: &CheckpointArgs,
    command: &str,
    inputs: Inputs,
) -> Result<(Saver, Option<Resumed<S>>)> {
    let resumed = match &ck.resume {
        Some(f) => load::<S>(f, command, &inputs)?,
        None => None,
    };
    let path = ck
        .checkpoint
        .clone()
        .or_else(|| ck.resume.clone())
        .context("--checkpoint or --resume")?;
    let sequence = resumed.as_ref().map_or(0, |r| r.sequence);
    let saver = Saver::new(path, ck.checkpoint_every, command, inputs, sequence)?;
    Ok((saver, resumed))
}

/// A checkpoint read from `--resume FILE`.
pub struct Resumed<S> {
    pub sequence: u64,
    pub output: Option<PartialOutput>,
    pub state: Option<S>,
}

fn show(v: Option<&Value>) -> String {
    match v {
        None | Some(Value::Null) => "not given".into(),
        Some(Value::String(s)) => s.clone(),
        Some(v) => v.to_string(),
    }
}

/// Reads `path`, checks it is a checkpoint of `command` with the same `inputs`; `None` when
/// the file does not exist (nothing to resume: the run starts over).
pub fn load<S: DeserializeOwned>(
    path: &Path,
    command: &str,
    inputs: &Inputs,
) -> Result<Option<Resumed<S>>> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            eprintln!(
                "nothing to resume: {} does not exist (no checkpoint was written); starting from the beginning",
                path.display()
            );
            return Ok(None);
        }
        Err(e) => {
            return Err(e).with_context(|| format!("cannot read checkpoint {}", path.display()))
        }
    };
    let refuse = |why: String| bad(format!("--resume {}: {why}", path.display()));
    let doc: Value = serde_json::from_str(&text).map_err(|e| {
        refuse(format!(
            "not a readable checkpoint (corrupt or truncated: {e}); delete it to start over"
        ))
    })?;
    if doc.get("schema").and_then(Value::as_str) != Some(SCHEMA) {
        return Err(refuse(
            "not a gough checkpoint (no \"schema\": \"gough-checkpoint\")".into(),
        ));
    }
    let version = doc.get("version").and_then(Value::as_u64);
    if version != Some(u64::from(VERSION)) {
        return Err(refuse(format!(
            "checkpoint format version {} is not supported (this gough reads version {VERSION})",
            show(doc.get("version"))
        )));
    }
    let was = doc.get("command").and_then(Value::as_str).unwrap_or("?");
    if was != command {
        return Err(refuse(format!(
            "the checkpoint is of `gough {was}`, not of `gough {command}`"
        )));
    }
    let saved = doc
        .get("inputs")
        .and_then(Value::as_object)
        .ok_or_else(|| refuse("the checkpoint has no inputs".into()))?;
    let keys: std::collections::BTreeSet<&String> = saved.keys().chain(inputs.0.keys()).collect();
    for k in keys {
        let (a, b) = (saved.get(k), inputs.0.get(k));
        if a != b {
            let what = if k.starts_with("--") {
                k.clone()
            } else {
                format!("the {k}")
            };
            return Err(refuse(format!(
                "{what} differs from the checkpointed run's ({} there, {} here); resume with \
                 the original command's options",
                show(a),
                show(b)
            )));
        }
    }
    let doc: Document<S> = serde_json::from_value(doc)
        .map_err(|e| refuse(format!("corrupt checkpoint ({e}); delete it to start over")))?;
    Ok(Some(Resumed {
        sequence: doc.sequence,
        output: doc.output,
        state: doc.state,
    }))
}

/// Writes checkpoints of one run and watches SIGINT / SIGTERM.
pub struct Saver {
    pub path: PathBuf,
    every: Duration,
    last: Instant,
    interrupt: Arc<AtomicBool>,
    command: String,
    inputs: BTreeMap<String, Value>,
    sequence: u64,
    warned: bool,
}

impl Saver {
    /// Checkpoints to `path`; installs the signal handlers (a second signal ends the process
    /// at once).
    pub fn new(
        path: PathBuf,
        every: f64,
        command: &str,
        inputs: Inputs,
        sequence: u64,
    ) -> Result<Self> {
        if !(every.is_finite() && every > 0.0) {
            return Err(bad(format!(
                "--checkpoint-every must be a positive number of seconds, got {every}"
            )));
        }
        let interrupt = Arc::new(AtomicBool::new(false));
        for (sig, code) in [
            (signal_hook::consts::SIGINT, 130),
            (signal_hook::consts::SIGTERM, 143),
        ] {
            signal_hook::flag::register_conditional_shutdown(sig, code, Arc::clone(&interrupt))
                .and_then(|_| signal_hook::flag::register(sig, Arc::clone(&interrupt)))
                .context("cannot install the signal handlers")?;
        }
        Ok(Self {
            path,
            every: Duration::try_from_secs_f64(every).unwrap_or(Duration::MAX),
            last: Instant::now(),
            interrupt,
            command: command.into(),
            inputs: inputs.0,
            sequence,
            warned: false,
        })
    }

    /// The flag set by SIGINT / SIGTERM.
    pub fn interrupt_flag(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.interrupt)
    }

    pub fn interrupted(&self) -> bool {
        self.interrupt.load(Ordering::Relaxed)
    }

    /// A checkpoint is due: the period has passed or a signal came.
    pub fn due(&self) -> bool {
        self.interrupted() || self.last.elapsed() >= self.every
    }

    /// Writes a checkpoint (atomically).
    pub fn save<S: Serialize>(
        &mut self,
        output: Option<PartialOutput>,
        state: Option<&S>,
    ) -> Result<()> {
        let doc = Document {
            schema: SCHEMA.into(),
            version: VERSION,
            command: self.command.clone(),
            sequence: self.sequence + 1,
            inputs: self.inputs.clone(),
            output,
            state,
        };
        crate::common::atomically(&self.path, |tmp| {
            let f = std::fs::File::create(tmp)?;
            let mut w = std::io::BufWriter::new(f);
            serde_json::to_writer(&mut w, &doc)?;
            writeln!(w)?;
            w.flush()?;
            Ok(())
        })
        .with_context(|| format!("cannot write checkpoint {}", self.path.display()))?;
        self.sequence += 1;
        self.last = Instant::now();
        Ok(())
    }

    /// [`Saver::save`] when due; `Ok(true)` when the run must stop (a signal came).
    pub fn poll<S: Serialize>(
        &mut self,
        output: impl FnOnce() -> Result<Option<PartialOutput>>,
        state: impl FnOnce() -> S,
    ) -> Result<bool> {
        if !self.due() {
            return Ok(false);
        }
        let stop = self.interrupted();
        let saved = output().and_then(|o| self.save(o, Some(&state())));
        match saved {
            Ok(()) => Ok(stop),
            Err(e) if stop => Err(e),
            Err(e) => {
                // A periodic checkpoint that failed: say so once and go on.
                if !self.warned {
                    eprintln!("warning: {e:#}");
                    self.warned = true;
                }
                self.last = Instant::now();
                Ok(false)
            }
        }
    }

    /// The run finished: the checkpoint is of no further use.
    pub fn finish(&self) {
        let _ = std::fs::remove_file(&self.path);
    }

    /// Tells how to resume (on stderr).
    pub fn tell_resume(&self) {
        eprintln!(
            "interrupted: the state is saved in {}; to resume, run:\n  {}",
            self.path.display(),
            resume_command(&self.path)
        );
    }
}

/// This process's command line with `--resume FILE` (unless it has one already).
fn resume_command(path: &Path) -> String {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let has_resume = args
        .iter()
        .any(|a| a == "--resume" || a.starts_with("--resume="));
    if !has_resume {
        args.push("--resume".into());
        args.push(path.to_string_lossy().into_owned());
    }
    std::iter::once("gough".to_string())
        .chain(args.iter().map(|a| quote(a)))
        .collect::<Vec<_>>()
        .join(" ")
}

/// `a` quoted for a POSIX shell when it needs it.
fn quote(a: &str) -> String {
    let plain = !a.is_empty()
        && a.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./:,=+@%".contains(c));
    if plain {
        a.to_string()
    } else {
        format!("'{}'", a.replace('\'', "'\\''"))
    }
}

#[cfg(test)]
mod tests {
    use super::quote;

    #[test]
    fn quoting() {
        assert_eq!(quote("--eps"), "--eps");
        assert_eq!(quote("-150:150,0:1"), "-150:150,0:1");
        assert_eq!(quote("a b"), "'a b'");
        assert_eq!(quote("it's"), "'it'\\''s'");
        assert_eq!(quote(""), "''");
    }
}
