//! Training beside the frame (GUI.md, "Learning"): a [`TrainingJob`] runs the core's
//! [`Trainer`] on a background thread in the window, or a bounded slice of it per frame in the
//! browser (no threads there); [`Runner::PLATFORM`] is the one place that decides. The
//! episodes it plays come back for the [`Replay`], which the app ([`crate::ui::training`])
//! runs again as core simulations (the recorded start, seed and controller of each).

use crate::clock::Instant;
use crate::scenario::{ControllerKind, Scenario};
use crate::sim::controller::Controller;
use crate::sim::training::{EpisodePlayed, Step, Trainer, TrainingResult};

/// Wall time per frame the browser spends training (s): the frame stays near 60 Hz beside it.
/// A step is never cut, so one frame may take one step longer (a `gain-search` generation).
pub const TRAIN_BUDGET_S: f64 = 0.008;

/// Wall time one replayed episode takes (s): it plays at its length over this speed.
pub const REPLAY_EPISODE_S: f64 = 0.5;

/// The first this many episodes of each iteration are replayed (the others are skipped).
pub const REPLAY_PER_ITERATION: usize = 3;

/// Where a [`TrainingJob`] trains.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Runner {
    /// On a background thread; the frame only collects its reports.
    #[cfg(not(target_arch = "wasm32"))]
    Thread,
    /// In the frame, steps for at most [`TRAIN_BUDGET_S`] each.
    Frames,
}

impl Runner {
    /// The window trains on a thread, the browser (wasm32 has no threads) in its frames.
    #[cfg(not(target_arch = "wasm32"))]
    pub const PLATFORM: Runner = Runner::Thread;
    #[cfg(target_arch = "wasm32")]
    pub const PLATFORM: Runner = Runner::Frames;
}

/// What a step reports to the frame.
struct Update {
    fraction: f64,
    iteration: (usize, usize),
    episodes: Vec<EpisodePlayed>,
    /// The start law, once it is known (sent once).
    start: Option<Controller>,
}

#[cfg(not(target_arch = "wasm32"))]
enum Message {
    Update(Update),
    Done(Result<TrainingResult, String>),
}

enum Work {
    #[cfg(not(target_arch = "wasm32"))]
    Thread {
        reports: std::sync::mpsc::Receiver<Message>,
        cancel: std::sync::Arc<std::sync::atomic::AtomicBool>,
    },
    /// The trainer (taken when it finishes).
    Frames(Option<Trainer>),
}

/// What a frame's [`TrainingJob::pump`] brought: the episodes played since the last frame,
/// and the outcome once training ended.
pub struct Pumped {
    pub episodes: Vec<EpisodePlayed>,
    pub outcome: Option<Result<TrainingResult, String>>,
}

/// A training run under way.
pub struct TrainingJob {
    /// The controller trained and its iterations (generations) per task.
    pub kind: ControllerKind,
    pub iterations: usize,
    /// The scenario trained on (the replay's base).
    pub scenario: Scenario,
    /// The part done, 0 to 1.
    pub fraction: f64,
    /// Iterations (generations) completed, of the whole run's.
    pub iteration: (usize, usize),
    /// Episodes played so far.
    pub episodes_played: usize,
    /// The law training started from, once known.
    pub start_law: Option<Controller>,
    /// Frames that collected its reports (or stepped it) so far.
    pub frames: u64,
    /// The longest a frame spent stepping it, and all frames together (s; 0 on a thread).
    pub longest_frame_s: f64,
    pub busy_s: f64,
    /// The longest one step took (s; 0 on a thread): a frame's share is at most the budget
    /// and one step more.
    pub longest_step_s: f64,
    work: Work,
}

/// One step's report, the start law attached the first time it is known.
fn update(t: &Trainer, step: Step, start_sent: &mut bool) -> Update {
    let start = if *start_sent {
        None
    } else {
        t.start_controller().cloned()
    };
    *start_sent |= start.is_some();
    Update {
        fraction: t.fraction(),
        iteration: t.iteration(),
        episodes: step.episodes,
        start,
    }
}

impl TrainingJob {
    /// Start training `kind` for `iterations` on `scenario` where `runner` says; a scenario
    /// training refuses (starts outside the tube, too many steps) is refused before anything
    /// runs.
    pub fn start(
        scenario: &Scenario,
        kind: ControllerKind,
        iterations: usize,
        runner: Runner,
    ) -> Result<TrainingJob, String> {
        let trainer = Trainer::new(scenario, kind, iterations, None).map_err(|e| e.0)?;
        let work = match runner {
            #[cfg(not(target_arch = "wasm32"))]
            Runner::Thread => Self::spawn(trainer)?,
            Runner::Frames => Work::Frames(Some(trainer)),
        };
        Ok(TrainingJob {
            kind,
            iterations,
            scenario: scenario.clone(),
            fraction: 0.0,
            iteration: (0, 0),
            episodes_played: 0,
            start_law: None,
            frames: 0,
            longest_frame_s: 0.0,
            busy_s: 0.0,
            longest_step_s: 0.0,
            work,
        })
    }

    /// The trainer on its own thread, reporting every step; it stops at the next step once
    /// cancelled or once nobody listens.
    #[cfg(not(target_arch = "wasm32"))]
    fn spawn(mut trainer: Trainer) -> Result<Work, String> {
        use std::sync::atomic::{AtomicBool, Ordering};
        let (tx, reports) = std::sync::mpsc::channel();
        let cancel = std::sync::Arc::new(AtomicBool::new(false));
        let stop = cancel.clone();
        std::thread::Builder::new()
            .name("training".into())
            .spawn(move || {
                let mut start_sent = false;
                while !trainer.done() {
                    if stop.load(Ordering::Relaxed) {
                        return;
                    }
                    let message = match trainer.step() {
                        Ok(step) => Message::Update(update(&trainer, step, &mut start_sent)),
                        Err(e) => Message::Done(Err(e.0)),
                    };
                    let failed = matches!(message, Message::Done(_));
                    if tx.send(message).is_err() || failed {
                        return;
                    }
                }
                let _ = tx.send(Message::Done(trainer.finish().map_err(|e| e.0)));
            })
            .map_err(|e| format!("cannot start a training thread: {e}"))?;
        Ok(Work::Thread { reports, cancel })
    }

    fn apply(&mut self, u: Update, episodes: &mut Vec<EpisodePlayed>) {
        self.fraction = u.fraction;
        self.iteration = u.iteration;
        self.episodes_played += u.episodes.len();
        episodes.extend(u.episodes);
        if u.start.is_some() {
            self.start_law = u.start;
        }
    }

    /// The frame's share: collect the thread's reports, or step the trainer for at most
    /// [`TRAIN_BUDGET_S`] (at least one step).
    pub fn pump(&mut self) -> Pumped {
        self.frames += 1;
        let mut episodes = Vec::new();
        let mut outcome = None;
        let mut updates = Vec::new();
        let began = Instant::now();
        match &mut self.work {
            #[cfg(not(target_arch = "wasm32"))]
            Work::Thread { reports, .. } => loop {
                match reports.try_recv() {
                    Ok(Message::Update(u)) => updates.push(u),
                    Ok(Message::Done(r)) => {
                        outcome = Some(r);
                        break;
                    }
                    Err(std::sync::mpsc::TryRecvError::Empty) => break,
                    Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                        outcome = Some(Err("the training thread stopped".into()));
                        break;
                    }
                }
            },
            Work::Frames(slot) => {
                let mut start_sent = self.start_law.is_some();
                while let Some(t) = slot.as_mut() {
                    if t.done() {
                        outcome = slot.take().map(|t| t.finish().map_err(|e| e.0));
                        break;
                    }
                    let step_began = Instant::now();
                    let stepped = t.step();
                    self.longest_step_s =
                        self.longest_step_s.max(step_began.elapsed().as_secs_f64());
                    match stepped {
                        Ok(step) => updates.push(update(t, step, &mut start_sent)),
                        Err(e) => {
                            outcome = Some(Err(e.0));
                            *slot = None;
                            break;
                        }
                    }
                    if began.elapsed().as_secs_f64() >= TRAIN_BUDGET_S {
                        break;
                    }
                }
                let spent = began.elapsed().as_secs_f64();
                self.longest_frame_s = self.longest_frame_s.max(spent);
                self.busy_s += spent;
            }
        }
        for u in updates {
            self.apply(u, &mut episodes);
        }
        if matches!(outcome, Some(Ok(_))) {
            self.fraction = 1.0;
        }
        Pumped { episodes, outcome }
    }

    /// Stop training (the thread stops at its next step).
    pub fn cancel(self) {
        #[cfg(not(target_arch = "wasm32"))]
        if let Work::Thread { cancel, .. } = &self.work {
            cancel.store(true, std::sync::atomic::Ordering::Relaxed);
        }
    }
}

/// Which episode a replay shows: "training episode 3/8 of iteration 2 (policy 1)".
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReplayLabel {
    pub kind: ControllerKind,
    pub iteration: usize,
    pub index: usize,
    pub of: usize,
    pub policy: usize,
    pub task: usize,
}

impl ReplayLabel {
    fn of(e: &EpisodePlayed) -> ReplayLabel {
        ReplayLabel {
            kind: e.kind,
            iteration: e.iteration,
            index: e.index,
            of: e.of,
            policy: e.policy,
            task: e.task,
        }
    }

    /// In words, as the scene and the Learning panel show it.
    pub fn text(&self) -> String {
        if self.kind == ControllerKind::GainSearch {
            format!(
                "replay: gain-search generation {}'s incumbent on training start {}/{} (task {})",
                self.iteration,
                self.index + 1,
                self.of,
                self.task + 1
            )
        } else {
            format!(
                "replay: training episode {}/{} of iteration {} (policy {}, task {})",
                self.index + 1,
                self.of,
                self.iteration,
                self.policy,
                self.task + 1
            )
        }
    }
}

/// The episodes a replay shows of a training run: the first [`REPLAY_PER_ITERATION`] of each
/// iteration.
pub fn replayed(e: &EpisodePlayed) -> bool {
    e.index < REPLAY_PER_ITERATION
}

/// A replay under way: the episode shown, and the user's run to return to (the default: from
/// the first episode).
#[derive(Default)]
pub struct Replay {
    /// The next episode to show (an index into the learning state's episodes).
    pub next: usize,
    /// The episode shown now.
    pub current: Option<ReplayLabel>,
    /// The run the replay stands in for, back when it ends.
    pub saved: Option<crate::ui::run::RunState>,
}

impl Replay {
    /// The next episode to show of `episodes`, if one is there: in order, but while training
    /// is still under way (`live`) and more than one iteration behind, the newest iteration's
    /// first.
    pub fn pick(&mut self, episodes: &[EpisodePlayed], live: bool) -> Option<usize> {
        let newest = episodes.last()?.iteration;
        let shown = self.current.map_or(0, |c| c.iteration);
        if live
            && newest > shown + 1
            && let Some(i) = episodes.iter().position(|e| e.iteration == newest)
        {
            self.next = self.next.max(i);
        }
        let i = self.next;
        let e = episodes.get(i)?;
        self.next += 1;
        self.current = Some(ReplayLabel::of(e));
        Some(i)
    }
}
