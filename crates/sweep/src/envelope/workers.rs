//! The threads that compute a followed log's nodes ([`super::follow`]):
//! the nodes a sample waits for first, then those samples near the last
//! one would need ([`Atlas::ahead`]: a little off in WOB or k_c, a cell
//! deeper), computed while the log is idle. The follower never waits for
//! them: a sample whose nodes are not in yet gets a provisional line, and
//! its own once they are. A node's edges depend on its key only, so what
//! was computed ahead and what on demand give the same envelope.

use std::collections::{HashSet, VecDeque};
use std::sync::mpsc::{Receiver, channel};
use std::sync::{Arc, Condvar, Mutex};

use drillsweep_model::bifurcation::ContinuationSettings;
use drillsweep_model::envelope::atlas::{Atlas, Node, NodeEdges, NodeKey, node_edges};

type Computed = (NodeKey, Result<NodeEdges, String>);

#[derive(Default)]
struct Queue {
    urgent: VecDeque<Node>,
    ahead: VecDeque<Node>,
    closed: bool,
}

/// The node threads, and the nodes given to them not back yet.
pub(super) struct Workers {
    queue: Arc<(Mutex<Queue>, Condvar)>,
    rx: Receiver<Computed>,
    in_flight: HashSet<NodeKey>,
    /// Nodes computed, and of them failed.
    pub computed: usize,
    /// See `computed`.
    pub failed: usize,
}

impl Workers {
    /// Starts `threads` threads (they end when this is dropped).
    pub fn start(settings: &ContinuationSettings, threads: usize) -> Self {
        let queue = Arc::new((Mutex::new(Queue::default()), Condvar::new()));
        let (tx, rx) = channel();
        for _ in 0..threads.max(1) {
            let (q, tx, settings) = (Arc::clone(&queue), tx.clone(), settings.clone());
            std::thread::spawn(move || {
                loop {
                    let node = {
                        let (lock, cv) = &*q;
                        let Ok(mut g) = lock.lock() else { return };
                        loop {
                            if g.closed {
                                return;
                            }
                            if let Some(n) = g.urgent.pop_front().or_else(|| g.ahead.pop_front()) {
                                break n;
                            }
                            let Ok(next) = cv.wait(g) else { return };
                            g = next;
                        }
                    };
                    if tx.send((node.key, node_edges(&node, &settings))).is_err() {
                        return;
                    }
                }
            });
        }
        Self {
            queue,
            rx,
            in_flight: HashSet::new(),
            computed: 0,
            failed: 0,
        }
    }

    fn give(&mut self, nodes: Vec<Node>, urgent: bool) {
        let (lock, cv) = &*self.queue;
        let Ok(mut q) = lock.lock() else { return };
        for n in nodes {
            if self.in_flight.insert(n.key) {
                if urgent {
                    q.urgent.push_back(n);
                } else {
                    q.ahead.push_back(n);
                }
            } else if urgent {
                // Queued ahead: wanted now.
                if let Some(i) = q.ahead.iter().position(|m| m.key == n.key) {
                    if let Some(m) = q.ahead.remove(i) {
                        q.urgent.push_back(m);
                    }
                }
            }
        }
        cv.notify_all();
    }

    /// Nodes a sample waits for: before any node computed ahead.
    pub fn urgent(&mut self, nodes: Vec<Node>) {
        self.give(nodes, true);
    }

    /// Nodes to compute while nothing is waited for.
    pub fn ahead(&mut self, nodes: Vec<Node>) {
        self.give(nodes, false);
    }

    /// Whether every node given has come back.
    pub fn is_idle(&self) -> bool {
        self.in_flight.is_empty()
    }

    fn take(&mut self, c: Computed, map: &mut Atlas) {
        self.in_flight.remove(&c.0);
        self.computed += 1;
        self.failed += usize::from(c.1.is_err());
        map.fill([c]);
    }

    /// Takes the nodes that have come back; whether any had.
    pub fn drain(&mut self, map: &mut Atlas) -> bool {
        let mut any = false;
        while let Ok(c) = self.rx.try_recv() {
            self.take(c, map);
            any = true;
        }
        any
    }

    /// Waits for one node to come back (none: nothing is out).
    pub fn wait_one(&mut self, map: &mut Atlas) {
        if self.in_flight.is_empty() {
            return;
        }
        if let Ok(c) = self.rx.recv() {
            self.take(c, map);
        }
    }
}

impl Drop for Workers {
    fn drop(&mut self) {
        let (lock, cv) = &*self.queue;
        if let Ok(mut q) = lock.lock() {
            q.closed = true;
        }
        cv.notify_all();
    }
}
