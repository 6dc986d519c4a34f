//! Images derived from the frame on screen for the overlays and views (the out-of-gamut zebra,
//! one band in grey or false colour): whole-image work, so each runs on its own short-lived
//! thread, never on the UI thread. Latest request wins: an answer to an older key is dropped.

use std::sync::mpsc::{self, Receiver, Sender};
use std::time::Duration;

/// One derived value of type `T`, computed for a key of type `K` (what it depends on).
pub struct Derived<K, T> {
    /// The key last asked for, with its request number.
    asked: Option<(K, u64)>,
    /// The newest value that arrived for the key asked for.
    value: Option<T>,
    tx: Sender<(u64, T)>,
    rx: Receiver<(u64, T)>,
    next: u64,
    repaint: egui::Context,
}

impl<K: PartialEq, T: Send + 'static> Derived<K, T> {
    /// Nothing asked yet; `repaint` wakes the UI when a value arrives.
    pub fn new(repaint: egui::Context) -> Self {
        let (tx, rx) = mpsc::channel();
        Self { asked: None, value: None, tx, rx, next: 0, repaint }
    }

    /// Asks for the value of `key`, computed by `make` on a thread, unless it was the last key
    /// asked for. The value of the previous key stays until the new one arrives.
    pub fn want(&mut self, key: K, make: impl FnOnce() -> T + Send + 'static) {
        if self.asked.as_ref().is_some_and(|(k, _)| *k == key) {
            return;
        }
        self.next += 1;
        let (id, tx, repaint) = (self.next, self.tx.clone(), self.repaint.clone());
        let spawned = std::thread::Builder::new().name("spectone-derived".into()).spawn(move || {
            // The UI may have gone; then nobody needs the value.
            let _ = tx.send((id, make()));
            repaint.request_repaint();
        });
        if spawned.is_ok() {
            self.asked = Some((key, id));
        }
    }

    /// Takes what arrived; true when a value for the key asked for came in.
    pub fn poll(&mut self) -> bool {
        let newest = self.asked.as_ref().map(|(_, id)| *id);
        let mut arrived = false;
        for (id, value) in self.rx.try_iter() {
            if Some(id) == newest {
                self.value = Some(value);
                arrived = true;
            }
        }
        arrived
    }

    /// The value for the key asked for (or the previous key's, until it arrives).
    pub fn value(&self) -> Option<&T> {
        self.value.as_ref()
    }

    /// Waits up to `timeout` for the value of the key asked for; true when it came (tests).
    pub fn wait(&mut self, timeout: Duration) -> bool {
        let Some(newest) = self.asked.as_ref().map(|(_, id)| *id) else { return false };
        while let Ok((id, value)) = self.rx.recv_timeout(timeout) {
            if id == newest {
                self.value = Some(value);
                return true;
            }
        }
        false
    }

    /// Forgets the key and the value (the overlay was switched off).
    pub fn clear(&mut self) {
        self.asked = None;
        self.value = None;
    }
}
