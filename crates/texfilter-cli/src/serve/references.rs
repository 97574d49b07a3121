//! The supersampled reference, rendered in the background and cached per view.
//!
//! A reference takes seconds (hundreds of samples per pixel), so it never runs on the
//! request path: a request asks for it ([`References::request`]), one worker thread
//! renders one reference at a time in its own thread pool (leaving a core to the
//! interactive renders on small machines), and the page polls its progress. Only the
//! newest request waits: asking for another view replaces a queued one, as a dragging
//! user has moved on. Finished references are kept for the last few views.

use std::collections::VecDeque;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex};

use texfilter::framebuffer::RenderedImage;
use texfilter::reference::ReferenceOptions;
use texfilter::scene::Scene;

/// References kept (a 512x512 one is 6 MiB).
const CACHE: usize = 8;

/// Identifies a reference: everything its image depends on, as text.
pub type Key = String;

/// The key of `opts` on `scene` (named by its choice in `scene_key`; the camera is the
/// one actually used, so explicit defaults and omitted ones give the same key).
pub fn key(scene_key: &str, scene: &Scene, opts: &ReferenceOptions) -> Key {
    format!("{scene_key}|{:?}|{:?}", scene.camera(), opts)
}

/// Where a reference stands.
#[derive(Clone)]
pub enum Status {
    Ready(Arc<RenderedImage>),
    /// Rendering, this fraction done.
    Running(f64),
    /// Waiting for the worker.
    Queued,
}

impl Status {
    pub fn json(&self) -> serde_json::Value {
        match self {
            Status::Ready(_) => serde_json::json!({"state": "ready", "progress": 1.0}),
            Status::Running(p) => serde_json::json!({"state": "running", "progress": p}),
            Status::Queued => serde_json::json!({"state": "queued", "progress": 0.0}),
        }
    }
}

struct Job {
    key: Key,
    scene: Scene,
    opts: ReferenceOptions,
}

#[derive(Default)]
struct State {
    done: VecDeque<(Key, Arc<RenderedImage>)>,
    running: Option<Key>,
    queued: Option<Job>,
}

struct Shared {
    state: Mutex<State>,
    wake: Condvar,
    /// Tiles done and total of the running reference.
    done_tiles: AtomicU64,
    total_tiles: AtomicU64,
}

pub struct References {
    shared: Arc<Shared>,
}

impl References {
    /// Starts the worker thread.
    pub fn start() -> Self {
        let shared = Arc::new(Shared {
            state: Mutex::new(State::default()),
            wake: Condvar::new(),
            done_tiles: AtomicU64::new(0),
            total_tiles: AtomicU64::new(1),
        });
        let threads = std::thread::available_parallelism()
            .map_or(1, |n| n.get().saturating_sub(1))
            .max(1);
        let worker = shared.clone();
        std::thread::Builder::new()
            .name("reference".into())
            .spawn(move || work(&worker, threads))
            .expect("spawn the reference worker");
        References { shared }
    }

    /// The reference if it is ready; otherwise where it stands.
    pub fn status(&self, key: &str) -> Option<Status> {
        let s = self.shared.state.lock().expect("reference lock");
        if let Some((_, img)) = s.done.iter().find(|(k, _)| k == key) {
            return Some(Status::Ready(img.clone()));
        }
        if s.running.as_deref() == Some(key) {
            let done = self.shared.done_tiles.load(Ordering::Relaxed) as f64;
            let total = self.shared.total_tiles.load(Ordering::Relaxed).max(1) as f64;
            return Some(Status::Running((done / total).min(1.0)));
        }
        if s.queued.as_ref().is_some_and(|j| j.key == key) {
            return Some(Status::Queued);
        }
        None
    }

    /// Asks for the reference of `key`: ready, running, or queued now (replacing any other
    /// queued view).
    pub fn request(&self, key: Key, scene: &Scene, opts: ReferenceOptions) -> Status {
        if let Some(status) = self.status(&key) {
            return status;
        }
        let mut s = self.shared.state.lock().expect("reference lock");
        s.queued = Some(Job {
            key,
            scene: scene.clone(),
            opts,
        });
        self.shared.wake.notify_one();
        Status::Queued
    }
}

/// The worker: renders queued references one at a time, forever.
fn work(shared: &Shared, threads: usize) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("reference-{i}"))
        .build()
        .expect("reference thread pool");
    loop {
        let job = {
            let mut s = shared.state.lock().expect("reference lock");
            loop {
                if let Some(job) = s.queued.take() {
                    s.running = Some(job.key.clone());
                    break job;
                }
                s = shared.wake.wait(s).expect("reference lock");
            }
        };
        shared.done_tiles.store(0, Ordering::Relaxed);
        shared.total_tiles.store(1, Ordering::Relaxed);
        let image = pool.install(|| {
            texfilter::reference::render(&job.scene, &job.opts, &|done, total| {
                shared.done_tiles.store(done, Ordering::Relaxed);
                shared.total_tiles.store(total, Ordering::Relaxed);
            })
        });
        let mut s = shared.state.lock().expect("reference lock");
        s.running = None;
        // Settings were validated before queueing; an error here leaves nothing cached
        // and the next request queues the view again.
        if let Ok(image) = image {
            s.done.push_back((job.key, Arc::new(image)));
            while s.done.len() > CACHE {
                s.done.pop_front();
            }
        }
    }
}
