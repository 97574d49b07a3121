//! How many renders run at once, and which requests are still worth rendering.
//!
//! A dragging client sends a request per mouse move; rendering them all in order would put
//! the screen ever further behind the hand. So each client numbers its requests
//! (`client`, `seq`); a request that is overtaken while it waits for a render slot is
//! dropped (409) instead of rendered, and the page aborts the fetches it no longer needs.
//! At most `max_renders` renders run; at most `max_waiting` requests wait for one, and the
//! rest are answered 503 with Retry-After.

use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use axum::http::StatusCode;
use tokio::sync::{OwnedSemaphorePermit, Semaphore};

use super::error::{ApiError, ApiResult};

/// Clients remembered for newest-wins before the table is cleared.
const MAX_CLIENTS: usize = 4096;

pub struct Gate {
    slots: Arc<Semaphore>,
    waiting: AtomicUsize,
    max_waiting: usize,
    newest: Mutex<HashMap<String, u64>>,
}

/// Who sent a request, and its number in that client's sequence.
#[derive(Clone, Debug, Default)]
pub struct Ticket {
    pub client: Option<String>,
    pub seq: u64,
}

impl Gate {
    pub fn new(max_renders: usize, max_waiting: usize) -> Self {
        Gate {
            slots: Arc::new(Semaphore::new(max_renders)),
            waiting: AtomicUsize::new(0),
            max_waiting,
            newest: Mutex::new(HashMap::new()),
        }
    }

    /// Records `ticket` as its client's newest request when it is.
    fn note(&self, ticket: &Ticket) {
        if let Some(c) = &ticket.client {
            let mut newest = self.newest.lock().expect("gate lock");
            if newest.len() >= MAX_CLIENTS && !newest.contains_key(c) {
                newest.clear();
            }
            let n = newest.entry(c.clone()).or_insert(0);
            *n = (*n).max(ticket.seq);
        }
    }

    /// Whether a newer request of the same client has arrived.
    pub fn superseded(&self, ticket: &Ticket) -> bool {
        match &ticket.client {
            Some(c) => self
                .newest
                .lock()
                .expect("gate lock")
                .get(c)
                .is_some_and(|&n| n > ticket.seq),
            None => false,
        }
    }

    /// Waits for a render slot; 503 when too many wait already, 409 when the request was
    /// overtaken while waiting.
    pub async fn enter(&self, ticket: &Ticket) -> ApiResult<OwnedSemaphorePermit> {
        self.note(ticket);
        if self.waiting.fetch_add(1, Ordering::SeqCst) >= self.max_waiting {
            self.waiting.fetch_sub(1, Ordering::SeqCst);
            return Err(ApiError::new(
                StatusCode::SERVICE_UNAVAILABLE,
                "busy: too many renders waiting; retry in a second",
            ));
        }
        let permit = self.slots.clone().acquire_owned().await;
        self.waiting.fetch_sub(1, Ordering::SeqCst);
        let permit = permit.map_err(|_| {
            ApiError::new(StatusCode::SERVICE_UNAVAILABLE, "the server is stopping")
        })?;
        if self.superseded(ticket) {
            return Err(superseded());
        }
        Ok(permit)
    }
}

pub fn superseded() -> ApiError {
    ApiError::new(
        StatusCode::CONFLICT,
        "superseded: a newer request of this client replaced it",
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ticket(seq: u64) -> Ticket {
        Ticket {
            client: Some("c".into()),
            seq,
        }
    }

    #[tokio::test]
    async fn newer_request_supersedes_a_waiting_one() {
        let gate = Gate::new(1, 4);
        let held = gate.enter(&ticket(1)).await.unwrap();
        gate.note(&ticket(3));
        assert!(gate.superseded(&ticket(2)));
        assert!(!gate.superseded(&ticket(3)));
        drop(held);
        let e = gate.enter(&ticket(2)).await.unwrap_err();
        assert_eq!(e.status, StatusCode::CONFLICT);
        assert!(gate.enter(&ticket(3)).await.is_ok());
    }

    #[tokio::test]
    async fn too_many_waiting_is_503() {
        let gate = Arc::new(Gate::new(1, 1));
        let _held = gate.enter(&Ticket::default()).await.unwrap();
        let g = gate.clone();
        let waiter = tokio::spawn(async move { g.enter(&Ticket::default()).await.map(|_| ()) });
        while gate.waiting.load(Ordering::SeqCst) == 0 {
            tokio::task::yield_now().await;
        }
        let e = gate.enter(&Ticket::default()).await.unwrap_err();
        assert_eq!(e.status, StatusCode::SERVICE_UNAVAILABLE);
        drop(_held);
        waiter.await.unwrap().unwrap();
    }
}
