//! Spectra of an image left in its file (`Source::Streamed`), read on a thread of their own: a
//! pixel's bands are a file read and a block decode, too slow for a frame. The panels ask for
//! the pixels they show ([`SpectrumReader::fetch`]); what a frame did not ask for is no longer
//! wanted ([`SpectrumReader::end_frame`]), so as the cursor moves the positions it left are
//! dropped unread, and the cache holds only the spectra still on screen (the hovered pixel and
//! the pins). The thread reads the wanted pixels one by one and wakes the UI after each.

use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;

use crate::core::readable::CauseChain;
use crate::core::source::Source;

/// A pixel of an image: the image by identity (the frame's `Arc`), and (column, row).
type Key = (Arc<Source>, (usize, usize));

fn same(a: &Key, b: &Key) -> bool {
    Arc::ptr_eq(&a.0, &b.0) && a.1 == b.1
}

/// A spectrum as the reader has it.
#[derive(Debug, Clone, PartialEq)]
pub enum Fetched {
    /// Asked for, not read yet.
    Reading,
    /// The bands as stored in the file.
    Read(Arc<[f32]>),
    /// The read failed (the file changed or went): the message.
    Failed(String),
}

/// What the UI and the thread share.
#[derive(Default)]
struct State {
    /// Pixels asked for in the frame being drawn.
    asked: Vec<Key>,
    /// Pixels the last drawn frame asked for: what the thread reads.
    wanted: Vec<Key>,
    /// Spectra read (or failed) of wanted pixels: never [`Fetched::Reading`].
    read: Vec<(Key, Fetched)>,
    /// File reads done so far.
    reads: u64,
    /// The UI is gone: the thread ends.
    closed: bool,
}

/// The UI's handle on the reading thread.
pub struct SpectrumReader {
    shared: Arc<(Mutex<State>, Condvar)>,
    thread: Option<JoinHandle<()>>,
}

impl SpectrumReader {
    /// Starts the thread; `repaint` is called after each spectrum read.
    pub fn spawn(repaint: impl Fn() + Send + 'static) -> std::io::Result<Self> {
        let shared = Arc::new((Mutex::new(State::default()), Condvar::new()));
        let thread_shared = Arc::clone(&shared);
        let thread =
            std::thread::Builder::new().name("spectone-spectra".into()).spawn(move || run(&thread_shared, &repaint))?;
        Ok(Self { shared, thread: Some(thread) })
    }

    fn lock(&self) -> MutexGuard<'_, State> {
        self.shared.0.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// The bands of pixel `at` of the streamed `source` if read, else [`Fetched::Reading`] (and
    /// the pixel is wanted for this frame). Never touches the file.
    pub fn fetch(&self, source: &Arc<Source>, at: (usize, usize)) -> Fetched {
        let key = (Arc::clone(source), at);
        let mut state = self.lock();
        if !state.asked.iter().any(|k| same(k, &key)) {
            state.asked.push(key.clone());
        }
        state.read.iter().find(|(k, _)| same(k, &key)).map_or(Fetched::Reading, |(_, fetched)| fetched.clone())
    }

    /// Ends a frame: the pixels it asked for become the wanted ones, spectra of others are
    /// forgotten, and the thread starts on what is missing.
    pub fn end_frame(&self) {
        let mut state = self.lock();
        let asked = std::mem::take(&mut state.asked);
        if asked.len() == state.wanted.len() && asked.iter().zip(&state.wanted).all(|(a, w)| same(a, w)) {
            return; // nothing changed: the common case while the cursor rests
        }
        state.read.retain(|(k, _)| asked.iter().any(|a| same(a, k)));
        state.wanted = asked;
        self.shared.1.notify_all();
    }

    /// File reads done so far (tests: how often the file was read, and never by the UI).
    pub fn reads(&self) -> u64 {
        self.lock().reads
    }
}

impl Drop for SpectrumReader {
    fn drop(&mut self) {
        self.lock().closed = true;
        self.shared.1.notify_all();
        if let Some(thread) = self.thread.take() {
            // A panic in a read has nothing left to report.
            let _ = thread.join();
        }
    }
}

/// The thread: reads the first wanted pixel not read yet, else sleeps until asked.
fn run(shared: &(Mutex<State>, Condvar), repaint: &dyn Fn()) {
    let (lock, asked) = shared;
    let mut state = lock.lock().unwrap_or_else(PoisonError::into_inner);
    loop {
        if state.closed {
            return;
        }
        let missing = state.wanted.iter().find(|w| !state.read.iter().any(|(k, _)| same(k, w))).cloned();
        let Some(key) = missing else {
            state = asked.wait(state).unwrap_or_else(PoisonError::into_inner);
            continue;
        };
        drop(state);
        let values = read(&key);
        state = lock.lock().unwrap_or_else(PoisonError::into_inner);
        state.reads += 1;
        // The cursor may have moved on meanwhile: keep only what is still wanted.
        if state.wanted.iter().any(|w| same(w, &key)) {
            state.read.push((key, values));
            drop(state);
            repaint();
            state = lock.lock().unwrap_or_else(PoisonError::into_inner);
        }
    }
}

/// The bands of the key's pixel from its file.
fn read((source, (col, row)): &Key) -> Fetched {
    match &**source {
        Source::Streamed(cube) => match cube.pixel(*col, *row) {
            Ok(values) => Fetched::Read(Arc::from(values)),
            Err(e) => Fetched::Failed(CauseChain(&e).to_string()),
        },
        _ => Fetched::Failed("the image is not read from its file".to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::{Duration, Instant};

    use crate::core::input::Input;
    use crate::core::source::{CubeHolding, OpenOptions};

    /// A 3×2 FLOAT EXR with bands at 500 and 600 nm, pixel p holding (p, 10 p) + 0.5, opened so
    /// it streams.
    fn streamed(dir: &std::path::Path) -> Arc<Source> {
        use exr::prelude::*;
        let path = dir.join("cube.exr");
        let band = |name: &str, scale: f32| {
            AnyChannel::new(Text::from(name), FlatSamples::F32((0..6).map(|p| scale * p as f32 + 0.5).collect()))
        };
        let channels = AnyChannels::sort(SmallVec::from_vec(vec![band("S0.500,0nm", 1.0), band("S0.600,0nm", 10.0)]));
        let layer = Layer::new((3, 2), LayerAttributes::default(), Encoding::UNCOMPRESSED, channels);
        Image::from_layer(layer).write().to_file(&path).unwrap();
        let options = OpenOptions { holding: CubeHolding::Streamed, ..OpenOptions::default() };
        let opened = Input::File { path, options }.open(&mut |_| std::ops::ControlFlow::Continue(())).unwrap();
        assert!(matches!(opened.source, Source::Streamed(_)), "the test file streams");
        Arc::new(opened.source)
    }

    /// Asks for `at` frame after frame until it is read.
    fn fetch_until_read(reader: &SpectrumReader, source: &Arc<Source>, at: (usize, usize)) -> Fetched {
        let deadline = Instant::now() + Duration::from_secs(30);
        loop {
            let fetched = reader.fetch(source, at);
            reader.end_frame();
            if fetched != Fetched::Reading || Instant::now() > deadline {
                return fetched;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
    }

    #[test]
    fn a_pixel_is_read_once_while_wanted_and_forgotten_when_not() {
        let dir = tempfile::tempdir().unwrap();
        let source = streamed(dir.path());
        let reader = SpectrumReader::spawn(|| {}).unwrap();
        assert_eq!(reader.fetch(&source, (2, 1)), Fetched::Reading, "the first frame does not wait");
        assert_eq!(reader.reads(), 0, "asking does not read: the thread starts at the end of the frame");
        reader.end_frame();
        // Pixel (2, 1) is p = 5: (5.5, 50.5).
        assert_eq!(fetch_until_read(&reader, &source, (2, 1)), Fetched::Read(Arc::from([5.5f32, 50.5])));
        let reads = reader.reads();
        for _ in 0..10 {
            assert!(matches!(reader.fetch(&source, (2, 1)), Fetched::Read(_)));
            reader.end_frame();
        }
        assert_eq!(reader.reads(), reads, "a read spectrum is not read again while it stays wanted");
        // A frame that does not ask for it forgets it.
        reader.end_frame();
        assert_eq!(reader.fetch(&source, (2, 1)), Fetched::Reading);
        reader.end_frame();
        assert_eq!(fetch_until_read(&reader, &source, (0, 0)), Fetched::Read(Arc::from([0.5f32, 0.5])));
    }

    #[test]
    fn a_pixel_outside_the_image_fails_with_a_message() {
        let dir = tempfile::tempdir().unwrap();
        let source = streamed(dir.path());
        let reader = SpectrumReader::spawn(|| {}).unwrap();
        assert!(matches!(fetch_until_read(&reader, &source, (3, 0)), Fetched::Failed(_)));
    }
}
