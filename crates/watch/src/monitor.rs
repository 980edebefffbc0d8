//! The service without the network: payloads in, messages out, one [`Diagnoser`] per motor.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime};

use motordiag_diagnose::{
    DiagnoseError, Diagnoser, DiagnoserConfig, DiagnosisModel, LogVerdict, WindowVerdict,
};
use serde::Serialize;
use typed_arena::Arena;

use crate::{Frame, Shard, TopicPattern, WatchError};

/// Where each motor's model comes from.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ModelChoice {
    /// A folder of models, `<id>.json` for motor `<id>` (`--models DIR`).
    pub dir: Option<PathBuf>,
    /// The model of every motor without its own file in `dir` (`--model FILE`). With neither
    /// `dir` nor `file`: the built-in model; with `dir` and no `file`, a motor without its
    /// file is an error for that motor.
    pub file: Option<PathBuf>,
}

/// Settings of a [`Monitor`].
#[derive(Debug, Clone)]
pub struct MonitorConfig {
    /// The currents' subscription (`plant/+/currents`).
    pub topic: TopicPattern,
    /// Which motors this process follows.
    pub shard: Shard,
    /// A motor silent this long gets a stale verdict.
    pub stale_after: Duration,
    /// How often the model files are checked for changes.
    pub reload_every: Duration,
    /// Windows in a motor's rolling verdict.
    pub rolling_windows: usize,
    /// Where the models come from.
    pub models: ModelChoice,
}

impl MonitorConfig {
    /// The defaults for `topic`: every motor, stale after 10 s, models checked every 2 s,
    /// rolling verdict over 10 windows, the built-in model.
    pub fn new(topic: TopicPattern) -> Self {
        MonitorConfig {
            topic,
            shard: Shard::default(),
            stale_after: Duration::from_secs(10),
            reload_every: Duration::from_secs(2),
            rolling_windows: 10,
            models: ModelChoice::default(),
        }
    }
}

/// A message to publish (QoS 1).
#[derive(Debug, Clone, PartialEq)]
pub struct Outgoing {
    /// The topic.
    pub topic: String,
    /// The payload (JSON).
    pub payload: Vec<u8>,
    /// Whether the broker keeps it for subscribers that come later.
    pub retain: bool,
}

/// The models loaded: they live as long as the arena, which outlives the [`Monitor`]
/// (a reloaded model's predecessor stays in memory until the service stops; a model file is
/// a few hundred KB and reloads are rare).
pub type ModelArena = Arena<DiagnosisModel>;

/// A file's modification time and length: a change of either reloads it.
type Stamp = (Option<SystemTime>, u64);

fn stamp(path: &Path) -> Option<Stamp> {
    let m = std::fs::metadata(path).ok()?;
    Some((m.modified().ok(), m.len()))
}

struct Loaded<'a> {
    model: &'a DiagnosisModel,
    stamp: Option<Stamp>,
}

/// What a motor's state is, on its verdict topic.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MotorState {
    /// Frames arrive.
    Live,
    /// No frame for [`MonitorConfig::stale_after`]: the verdict is that of the last windows
    /// seen, not of the motor now.
    Stale,
    /// The motor's frames cannot be diagnosed (the error says why).
    Error,
}

struct Motor<'a> {
    model_path: Option<PathBuf>,
    model: Option<&'a DiagnosisModel>,
    diag: Option<Diagnoser<'a>>,
    fs: Option<f64>,
    /// The next frame's expected sequence number and first-sample time (ns).
    expect: Option<(u64, u64)>,
    last_seen: Instant,
    state: MotorState,
    frames: u64,
    windows: u64,
    gaps: u64,
    error: Option<String>,
}

/// The rolling-verdict message of one motor (retained on `plant/<id>/verdict`).
#[derive(Serialize)]
struct MotorMessage<'v> {
    motor: &'v str,
    state: MotorState,
    /// Seconds since the motor's last frame.
    silent_s: f64,
    sample_rate_hz: Option<f64>,
    model: Option<&'v str>,
    frames: u64,
    windows: u64,
    gaps: u64,
    error: Option<&'v str>,
    rolling: Option<LogVerdict>,
}

/// The last problem the service saw.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Problem {
    /// The topic of the payload.
    pub topic: String,
    /// What was wrong.
    pub reason: String,
}

/// The service's counters, published on its status topic.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Status {
    /// `online`, or `offline` (the last will, or a clean stop).
    pub state: &'static str,
    /// The shard this process follows, `i/n`.
    pub shard: String,
    /// Motors followed.
    pub motors: usize,
    /// Motors whose verdict is stale.
    pub stale_motors: usize,
    /// Motors in error (rate change, no model, ...).
    pub error_motors: usize,
    /// Frames diagnosed.
    pub frames: u64,
    /// Windows diagnosed.
    pub windows: u64,
    /// Payloads that were not frames, or on topics that name no motor.
    pub malformed: u64,
    /// Frames dropped because the service's queue was full (a slow service).
    pub dropped: u64,
    /// Frames seen twice (a sequence number already diagnosed), ignored.
    pub duplicates: u64,
    /// Gaps (a sequence number or time jump) passed to the diagnosers.
    pub gaps: u64,
    /// Frames refused for their motor's error (a rate change, no model).
    pub refused: u64,
    /// Frames of motors another shard follows, ignored.
    pub other_shard: u64,
    /// Connections to the broker after the first.
    pub reconnects: u64,
    /// Models reloaded after their file changed.
    pub model_reloads: u64,
    /// Seconds since the service started.
    pub uptime_s: f64,
    /// The last malformed payload or motor error.
    pub last_problem: Option<Problem>,
}

/// The service's logic: [`handle`](Self::handle) each payload of the currents'
/// subscription, [`tick`](Self::tick) now and then; both give the messages to publish.
/// Deterministic given the payloads and the clock passed in.
pub struct Monitor<'a> {
    cfg: MonitorConfig,
    arena: &'a ModelArena,
    builtin: Option<&'a DiagnosisModel>,
    loaded: HashMap<PathBuf, Loaded<'a>>,
    motors: BTreeMap<String, Motor<'a>>,
    started: Instant,
    last_reload_check: Instant,
    status: Status,
}

impl<'a> Monitor<'a> {
    /// A monitor with no motor yet; models are loaded into `arena` as motors appear.
    /// Errors when `--models` is not a folder or the `--model` file does not load.
    pub fn new(
        cfg: MonitorConfig,
        arena: &'a ModelArena,
        now: Instant,
    ) -> Result<Self, WatchError> {
        if let Some(dir) = &cfg.models.dir {
            if !dir.is_dir() {
                return Err(WatchError::ModelsDir { path: dir.clone() });
            }
        }
        let shard = cfg.shard.to_string();
        let mut m = Monitor {
            cfg,
            arena,
            builtin: None,
            loaded: HashMap::new(),
            motors: BTreeMap::new(),
            started: now,
            last_reload_check: now,
            status: Status {
                state: "online",
                shard,
                motors: 0,
                stale_motors: 0,
                error_motors: 0,
                frames: 0,
                windows: 0,
                malformed: 0,
                dropped: 0,
                duplicates: 0,
                gaps: 0,
                refused: 0,
                other_shard: 0,
                reconnects: 0,
                model_reloads: 0,
                uptime_s: 0.0,
                last_problem: None,
            },
        };
        if let Some(file) = m.cfg.models.file.clone() {
            m.load(&file).map_err(|source| WatchError::Model {
                motor: "(all)".into(),
                source,
            })?;
        }
        Ok(m)
    }

    /// The settings.
    pub fn config(&self) -> &MonitorConfig {
        &self.cfg
    }

    /// Records the frames the network layer dropped in all (its queue full).
    pub fn set_dropped(&mut self, dropped: u64) {
        self.status.dropped = dropped;
    }

    /// Records a connection to the broker after the first.
    pub fn note_reconnect(&mut self) {
        self.status.reconnects += 1;
    }

    /// The counters now.
    pub fn status(&self, now: Instant) -> Status {
        let mut s = self.status.clone();
        s.motors = self.motors.len();
        s.stale_motors = self
            .motors
            .values()
            .filter(|m| m.state == MotorState::Stale)
            .count();
        s.error_motors = self
            .motors
            .values()
            .filter(|m| m.state == MotorState::Error)
            .count();
        s.uptime_s = now.saturating_duration_since(self.started).as_secs_f64();
        s
    }

    /// The ids of the motors followed, in order.
    pub fn motor_ids(&self) -> impl Iterator<Item = &str> {
        self.motors.keys().map(String::as_str)
    }

    /// One payload received on `topic`. The messages to publish are appended to `out`: the
    /// verdict of each window the frame completes (`…/verdict/window`) and then the motor's
    /// rolling verdict (`…/verdict`, retained). A payload that is not a frame, or a frame
    /// the motor cannot take, is counted and returned as the error; nothing else changes
    /// (no other motor is touched; the motor's own state stays).
    pub fn handle(
        &mut self,
        topic: &str,
        payload: &[u8],
        now: Instant,
        out: &mut Vec<Outgoing>,
    ) -> Result<(), WatchError> {
        let id = match self.cfg.topic.motor_id(topic) {
            Ok(id) => id,
            Err(e) => return Err(self.malformed(topic, e)),
        };
        if !self.cfg.shard.owns(id) {
            self.status.other_shard += 1;
            return Ok(());
        }
        let frame = match Frame::decode(payload) {
            Ok(f) => f,
            Err(e) => return Err(self.malformed(topic, e)),
        };
        if !self.motors.contains_key(id) {
            let motor = self.new_motor(id, now);
            self.motors.insert(id.to_string(), motor);
        }
        let result = self.push(id, &frame, now, out);
        if let Err(e) = &result {
            self.status.last_problem = Some(Problem {
                topic: topic.to_string(),
                reason: error_chain(e),
            });
        }
        result
    }

    fn malformed(&mut self, topic: &str, e: WatchError) -> WatchError {
        self.status.malformed += 1;
        self.status.last_problem = Some(Problem {
            topic: topic.to_string(),
            reason: e.to_string(),
        });
        e
    }

    /// Stale verdicts, model reloads: the messages to publish are appended to `out`.
    pub fn tick(&mut self, now: Instant, out: &mut Vec<Outgoing>) {
        let ids: Vec<String> = self
            .motors
            .iter()
            .filter(|(_, m)| {
                m.state == MotorState::Live
                    && now.saturating_duration_since(m.last_seen) >= self.cfg.stale_after
            })
            .map(|(id, _)| id.clone())
            .collect();
        for id in ids {
            if let Some(m) = self.motors.get_mut(&id) {
                m.state = MotorState::Stale;
            }
            self.publish_rolling(&id, now, out);
        }
        if now.saturating_duration_since(self.last_reload_check) >= self.cfg.reload_every {
            self.last_reload_check = now;
            self.reload(now, out);
        }
    }

    /// The status message (retained) on `topic`.
    pub fn status_message(&self, topic: &str, now: Instant) -> Outgoing {
        Outgoing {
            topic: topic.to_string(),
            payload: serde_json::to_vec(&self.status(now)).unwrap_or_default(),
            retain: true,
        }
    }

    /// The model file of motor `id`, `None` for the built-in model; `Err` when there is none.
    fn model_path(&self, id: &str) -> Result<Option<PathBuf>, String> {
        if let Some(dir) = &self.cfg.models.dir {
            let own = dir.join(format!("{id}.json"));
            if own.is_file() {
                return Ok(Some(own));
            }
            return match &self.cfg.models.file {
                Some(f) => Ok(Some(f.clone())),
                None => Err(format!(
                    "no model for motor {id:?}: {} does not exist (and no --model for the others)",
                    own.display()
                )),
            };
        }
        Ok(self.cfg.models.file.clone())
    }

    fn load(&mut self, path: &Path) -> Result<&'a DiagnosisModel, DiagnoseError> {
        if let Some(l) = self.loaded.get(path) {
            return Ok(l.model);
        }
        let st = stamp(path);
        let model: &'a DiagnosisModel = self.arena.alloc(DiagnosisModel::from_path(path)?);
        self.loaded
            .insert(path.to_path_buf(), Loaded { model, stamp: st });
        Ok(model)
    }

    fn model_for(&mut self, path: &Option<PathBuf>) -> Result<&'a DiagnosisModel, String> {
        match path {
            Some(p) => self.load(p).map_err(|e| error_chain(&e)),
            None => Ok(*self.builtin.get_or_insert_with(|| {
                self.arena
                    .alloc(std::sync::Arc::unwrap_or_clone(DiagnosisModel::builtin()))
            })),
        }
    }

    fn new_motor(&mut self, id: &str, now: Instant) -> Motor<'a> {
        let mut m = Motor {
            model_path: None,
            model: None,
            diag: None,
            fs: None,
            expect: None,
            last_seen: now,
            state: MotorState::Live,
            frames: 0,
            windows: 0,
            gaps: 0,
            error: None,
        };
        match self.model_path(id) {
            Ok(path) => match self.model_for(&path) {
                Ok(model) => {
                    m.model = Some(model);
                    m.model_path = path;
                }
                Err(e) => m.error = Some(e),
            },
            Err(e) => m.error = Some(e),
        }
        m
    }

    fn push(
        &mut self,
        id: &str,
        frame: &Frame,
        now: Instant,
        out: &mut Vec<Outgoing>,
    ) -> Result<(), WatchError> {
        let rolling = self.cfg.rolling_windows;
        let Some(m) = self.motors.get_mut(id) else {
            return Ok(());
        };
        m.last_seen = now;
        let revived = m.state == MotorState::Stale;
        if revived {
            m.state = MotorState::Live;
        }
        let Some(model) = m.model else {
            let first = m.state != MotorState::Error || revived;
            m.state = MotorState::Error;
            self.status.refused += 1;
            let e = m.error.clone().unwrap_or_default();
            if first {
                self.publish_rolling(id, now, out);
            }
            return Err(WatchError::NoModel {
                motor: id.to_string(),
                reason: e,
            });
        };
        let fs = frame.sample_rate_hz;
        match m.fs {
            Some(was) if was != fs => {
                let e = WatchError::RateChange {
                    motor: id.to_string(),
                    was_hz: was,
                    now_hz: fs,
                };
                let text = e.to_string();
                let changed = m.error.as_deref() != Some(text.as_str());
                m.state = MotorState::Error;
                m.error = Some(text);
                self.status.refused += 1;
                if changed || revived {
                    self.publish_rolling(id, now, out);
                }
                return Err(e);
            }
            Some(_) => {
                if m.state == MotorState::Error && m.diag.is_some() {
                    // Back at its rate: the rate error is over.
                    m.state = MotorState::Live;
                    m.error = None;
                }
            }
            None => {
                let cfg = DiagnoserConfig {
                    rolling_windows: rolling,
                    ..DiagnoserConfig::default()
                };
                match Diagnoser::with_config(model, fs, cfg) {
                    Ok(d) => {
                        m.diag = Some(d);
                        m.fs = Some(fs);
                    }
                    Err(source) => {
                        let e = WatchError::Diagnose {
                            motor: id.to_string(),
                            source,
                        };
                        m.state = MotorState::Error;
                        m.error = Some(error_chain(&e));
                        self.status.refused += 1;
                        self.publish_rolling(id, now, out);
                        return Err(e);
                    }
                }
            }
        }
        let Some(diag) = m.diag.as_mut() else {
            return Ok(());
        };
        let period_ns = 1e9 / fs;
        let n = frame.len() as u64;
        let mut windows: Vec<WindowVerdict> = Vec::new();
        if let Some((seq, t_ns)) = m.expect {
            if frame.seq < seq && frame.seq != 0 {
                self.status.duplicates += 1;
                return Ok(());
            }
            let dt = frame.t0_ns as f64 - t_ns as f64;
            if frame.seq != seq || dt.abs() > 1.5 * period_ns {
                m.gaps += 1;
                self.status.gaps += 1;
                let missing_s = (dt / 1e9).max(0.0);
                if let Some(w) = diag.gap(missing_s).map_err(|source| WatchError::Diagnose {
                    motor: id.to_string(),
                    source,
                })? {
                    windows.push(w);
                }
            }
        }
        let pushed = match &frame.voltages {
            Some([va, vb, vc]) if diag.uses_voltages() => diag.push_into_with_voltages(
                [&frame.ia, &frame.ib, &frame.ic],
                [va, vb, vc],
                &mut windows,
            ),
            _ => diag.push_into(&frame.ia, &frame.ib, &frame.ic, &mut windows),
        };
        if let Err(source) = pushed {
            let e = WatchError::Diagnose {
                motor: id.to_string(),
                source,
            };
            let text = error_chain(&e);
            let changed = m.error.as_deref() != Some(text.as_str());
            m.state = MotorState::Error;
            m.error = Some(text);
            self.status.refused += 1;
            if changed {
                self.publish_rolling(id, now, out);
            }
            return Err(e);
        }
        // A service never finishes: keep only the rolling windows.
        diag.forget_history();
        m.expect = Some((
            frame.seq.wrapping_add(1),
            frame
                .t0_ns
                .saturating_add((n as f64 * period_ns).round() as u64),
        ));
        m.frames += 1;
        m.windows += windows.len() as u64;
        self.status.frames += 1;
        self.status.windows += windows.len() as u64;
        let window_topic = self.cfg.topic.window_topic(id);
        for w in &windows {
            out.push(Outgoing {
                topic: window_topic.clone(),
                payload: serde_json::to_vec(w).unwrap_or_default(),
                retain: false,
            });
        }
        if !windows.is_empty() || revived {
            self.publish_rolling(id, now, out);
        }
        Ok(())
    }

    fn publish_rolling(&self, id: &str, now: Instant, out: &mut Vec<Outgoing>) {
        let Some(m) = self.motors.get(id) else {
            return;
        };
        let msg = MotorMessage {
            motor: id,
            state: m.state,
            silent_s: now.saturating_duration_since(m.last_seen).as_secs_f64(),
            sample_rate_hz: m.fs,
            model: m.model.map(DiagnosisModel::source),
            frames: m.frames,
            windows: m.windows,
            gaps: m.gaps,
            error: m.error.as_deref(),
            rolling: m.diag.as_ref().map(Diagnoser::rolling),
        };
        out.push(Outgoing {
            topic: self.cfg.topic.verdict_topic(id),
            payload: serde_json::to_vec(&msg).unwrap_or_default(),
            retain: true,
        });
    }

    /// Reloads the model files that changed, and gives each motor the model it should have
    /// now (its own file may have appeared); a motor whose model changes starts a new
    /// diagnoser (its windows so far were of the old model).
    fn reload(&mut self, now: Instant, out: &mut Vec<Outgoing>) {
        let changed: Vec<PathBuf> = self
            .loaded
            .iter()
            .filter(|(p, l)| stamp(p) != l.stamp)
            .map(|(p, _)| p.clone())
            .collect();
        for p in &changed {
            match DiagnosisModel::from_path(p) {
                Ok(model) => {
                    let model: &'a DiagnosisModel = self.arena.alloc(model);
                    self.loaded.insert(
                        p.clone(),
                        Loaded {
                            model,
                            stamp: stamp(p),
                        },
                    );
                    self.status.model_reloads += 1;
                }
                Err(e) => {
                    // Keep the model in use; try again when the file changes again.
                    if let Some(l) = self.loaded.get_mut(p) {
                        l.stamp = stamp(p);
                    }
                    self.status.last_problem = Some(Problem {
                        topic: p.display().to_string(),
                        reason: format!(
                            "model not reloaded, the old one kept: {}",
                            error_chain(&e)
                        ),
                    });
                }
            }
        }
        let ids: Vec<String> = self.motors.keys().cloned().collect();
        for id in ids {
            let Ok(path) = self.model_path(&id) else {
                continue;
            };
            let Ok(model) = self.model_for(&path) else {
                continue;
            };
            let Some(m) = self.motors.get_mut(&id) else {
                continue;
            };
            if m.model.is_some_and(|old| std::ptr::eq(old, model)) {
                continue;
            }
            m.model = Some(model);
            m.model_path = path;
            m.diag = None;
            m.fs = None;
            m.expect = None;
            m.error = None;
            if m.state == MotorState::Error {
                m.state = MotorState::Live;
            }
            self.publish_rolling(&id, now, out);
        }
    }
}

/// An error and its causes, `: `-separated.
fn error_chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        s.push_str(": ");
        s.push_str(&c.to_string());
        cause = c.source();
    }
    s
}
