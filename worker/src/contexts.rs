//! The contexts a worker has fetched, by id, so that each is asked for once while it is in use.

use std::collections::VecDeque;
use std::sync::Arc;

use bha_eval::EvalContext;

/// Contexts by id, the most recently used last; the least recently used leaves when full.
#[derive(Debug)]
pub(crate) struct ContextCache {
    capacity: usize,
    entries: VecDeque<(String, Arc<EvalContext>)>,
}

impl ContextCache {
    /// An empty cache holding up to `capacity` contexts.
    pub fn new(capacity: usize) -> Self {
        ContextCache {
            capacity,
            entries: VecDeque::new(),
        }
    }

    /// The context `id`, now the most recently used.
    pub fn get(&mut self, id: &str) -> Option<Arc<EvalContext>> {
        let pos = self.entries.iter().position(|(k, _)| k == id)?;
        let entry = self.entries.remove(pos)?;
        let ctx = Arc::clone(&entry.1);
        self.entries.push_back(entry);
        Some(ctx)
    }

    /// Adds a context, dropping the least recently used one if full.
    pub fn insert(&mut self, id: String, ctx: Arc<EvalContext>) {
        if self.entries.len() >= self.capacity {
            self.entries.pop_front();
        }
        self.entries.push_back((id, ctx));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn probe(wait_us: u64) -> Arc<EvalContext> {
        Arc::new(EvalContext::TimedProbe { wait_us })
    }

    #[test]
    fn the_least_recently_used_context_leaves_first() {
        let mut cache = ContextCache::new(2);
        cache.insert("a".into(), probe(1));
        cache.insert("b".into(), probe(2));
        // Using "a" makes "b" the least recently used.
        assert!(matches!(
            cache.get("a").as_deref(),
            Some(EvalContext::TimedProbe { wait_us: 1 })
        ));
        cache.insert("c".into(), probe(3));
        assert!(cache.get("b").is_none());
        assert!(cache.get("a").is_some());
        assert!(cache.get("c").is_some());
        assert!(cache.get("z").is_none());
    }
}
