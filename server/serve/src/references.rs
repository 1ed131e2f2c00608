//! The retargeted references sessions share: built once per configuration (by a job that runs
//! without holding the service) and kept while a session uses them.

use std::collections::HashMap;
use std::sync::Arc;

use kinecorr_motion::RetargetingConfig;
use kinecorr_task::{Library, ReferenceKey, reference::Reference};

/// References kept beyond those open sessions use.
const MAX_CACHED_REFERENCES: usize = 8;

/// What building an `Open`'s missing references needs, taken from the service so that the
/// build runs unlocked.
pub struct ReferenceJob {
    /// The reference cache's keys still missing.
    pub keys: Vec<ReferenceKey>,
    library: Arc<Library>,
    retargeting: RetargetingConfig,
}

/// References a [`ReferenceJob`] built, by key (None where the build failed: the `Open` then
/// says why).
pub type BuiltReferences = Vec<(ReferenceKey, Option<Reference>)>;

impl ReferenceJob {
    /// Retargets each missing clip.
    pub fn build(&self) -> BuiltReferences {
        self.keys
            .iter()
            .map(|&k| (k, self.library.build_reference(k, &self.retargeting).ok()))
            .collect()
    }
}

/// Retargeted references by [`Library::reference_key`]: built once, shared by every session
/// whose config gives the same key.
#[derive(Default)]
pub(crate) struct ReferenceCache {
    by_key: HashMap<ReferenceKey, Arc<Reference>>,
}

impl ReferenceCache {
    pub(crate) fn get(&self, key: &ReferenceKey) -> Option<&Arc<Reference>> {
        self.by_key.get(key)
    }

    pub(crate) fn contains(&self, key: &ReferenceKey) -> bool {
        self.by_key.contains_key(key)
    }

    /// How many references are cached.
    #[cfg(test)]
    pub(crate) fn len(&self) -> usize {
        self.by_key.len()
    }

    /// Caches `reference` under `key` (unless one is there already) and returns the cached one.
    /// The cache stays small: past `MAX_CACHED_REFERENCES` (or `clips`, the library's size, if
    /// more) references no open session uses are forgotten.
    pub(crate) fn keep(
        &mut self,
        key: ReferenceKey,
        reference: Reference,
        clips: usize,
    ) -> Arc<Reference> {
        if self.by_key.len() >= MAX_CACHED_REFERENCES.max(clips) {
            self.by_key.retain(|_, r| Arc::strong_count(r) > 1);
        }
        self.by_key
            .entry(key)
            .or_insert(Arc::new(reference))
            .clone()
    }
}

impl ReferenceJob {
    /// The job for `keys` of `library`.
    pub(crate) fn new(
        keys: Vec<ReferenceKey>,
        library: Arc<Library>,
        retargeting: RetargetingConfig,
    ) -> Self {
        Self {
            keys,
            library,
            retargeting,
        }
    }
}
