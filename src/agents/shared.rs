//! The files agents play from (behaviour models, RL policies), read once and shared: a
//! benchmark makes a fresh agent per episode, and while any agent holds a file's contents
//! the file is not read again. Held weakly by (path, length, modification time), so a
//! study that plays dozens of models in turn (every DAgger iterate) holds only those in
//! play (a Fall of the Empire model takes about 0.3–0.5 GB in memory).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock, Weak};

type FileKey = (PathBuf, u64, Option<std::time::SystemTime>);

/// Loaded files of one kind.
pub struct FileCache<T>(OnceLock<Mutex<HashMap<FileKey, Weak<T>>>>);

impl<T> FileCache<T> {
    pub const fn new() -> Self {
        FileCache(OnceLock::new())
    }

    /// The contents of `path` as `read` makes them, or the ones an agent already holds
    /// (same file version).
    pub fn load(
        &self,
        path: &Path,
        read: impl FnOnce(&Path) -> Result<T, String>,
    ) -> Result<Arc<T>, String> {
        let meta = std::fs::metadata(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let key = (path.to_path_buf(), meta.len(), meta.modified().ok());
        let cache = self.0.get_or_init(|| Mutex::new(HashMap::new()));
        if let Some(m) = cache
            .lock()
            .ok()
            .and_then(|c| c.get(&key).and_then(Weak::upgrade))
        {
            return Ok(m);
        }
        let m = Arc::new(read(path)?);
        if let Ok(mut c) = cache.lock() {
            c.retain(|_, w| w.strong_count() > 0);
            c.insert(key, Arc::downgrade(&m));
        }
        Ok(m)
    }
}

impl<T> Default for FileCache<T> {
    fn default() -> Self {
        Self::new()
    }
}
