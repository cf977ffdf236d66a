//! Shared-memory housekeeping after a run: remove what dead nodes left behind and list any file
//! of the run's prefix that survived, so the supervisor can prove it left nothing.

use crate::{config_for_prefix, BusError, Ipc};
use iceoryx2::prelude::*;
use std::path::{Path, PathBuf};

/// Where iceoryx2 keeps its files on Linux: its root path and POSIX shared memory.
const IOX_DIRS: [&str; 2] = ["/tmp/iceoryx2", "/dev/shm"];

/// Removes the stale resources of every dead node of the run `prefix`; returns how many.
///
/// # Errors
/// [`BusError::InvalidPrefix`]; a failure to list nodes is reported as [`BusError::Node`].
pub fn remove_dead_nodes(prefix: &str) -> Result<usize, BusError> {
    let config = config_for_prefix(prefix)?;
    let mut removed = 0;
    Node::<Ipc>::list(&config, |state| {
        if let NodeState::Dead(view) = state {
            if view.try_remove_stale_resources().is_ok() {
                removed += 1;
            }
        }
        CallbackProgression::Continue
    })
    .map_err(|e| BusError::Node {
        name: "(list)".into(),
        detail: format!("{e:?}"),
    })?;
    Ok(removed)
}

/// Every file under iceoryx2's directories whose name starts with `prefix`.
pub fn leftover_files(prefix: &str) -> Vec<PathBuf> {
    let mut found = Vec::new();
    for dir in IOX_DIRS {
        collect(Path::new(dir), prefix, &mut found, 0);
    }
    found
}

fn collect(dir: &Path, prefix: &str, found: &mut Vec<PathBuf>, depth: usize) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        let name_matches = entry.file_name().to_string_lossy().starts_with(prefix);
        if name_matches {
            found.push(path.clone());
        }
        if depth < 4 && path.is_dir() && !name_matches {
            collect(&path, prefix, found, depth + 1);
        }
    }
}

/// Deletes the given leftovers (files or directories); returns those it could not delete.
pub fn remove_files(paths: &[PathBuf]) -> Vec<PathBuf> {
    paths
        .iter()
        .filter(|p| {
            let r = if p.is_dir() {
                std::fs::remove_dir_all(p)
            } else {
                std::fs::remove_file(p)
            };
            r.is_err() && p.exists()
        })
        .cloned()
        .collect()
}
