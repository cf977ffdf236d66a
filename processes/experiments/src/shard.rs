//! Splitting a list of scenario files into shards, for a cluster's job array.
//!
//! `--shard I/N` takes, of the files sorted by name, those whose 0-based index `k` has
//! `k % N == I`. Shard indices are 0-based like Kubernetes' `JOB_COMPLETION_INDEX`; with Slurm
//! submit `--array=0-(N-1)` and pass `--shard $SLURM_ARRAY_TASK_ID/N`. Every file lands in
//! exactly one shard, and the shards differ in size by at most one.

use std::path::{Path, PathBuf};

/// Shard `index` of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 0-based index, below `count`.
    pub index: usize,
    /// Number of shards, at least 1.
    pub count: usize,
}

/// A `--shard` value could not be parsed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("--shard: expected I/N with 0 <= I < N (0-based, e.g. 0/4), found {found:?}")]
pub struct ShardParseError {
    /// The text given.
    pub found: String,
}

impl std::str::FromStr for Shard {
    type Err = ShardParseError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || ShardParseError { found: s.into() };
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

impl Shard {
    /// The whole list as one shard.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Whether item `k` of the sorted list belongs to this shard.
    pub fn takes(&self, k: usize) -> bool {
        k % self.count == self.index
    }

    /// This shard's part of `items` (which the caller has sorted).
    pub fn select<'a, T>(&self, items: &'a [T]) -> Vec<&'a T> {
        items
            .iter()
            .enumerate()
            .filter(|(k, _)| self.takes(*k))
            .map(|(_, x)| x)
            .collect()
    }
}

/// The `*.toml` files directly in `dir`, sorted by file name.
///
/// # Errors
/// The I/O error, as text naming `dir`.
pub fn scenario_files(dir: &Path) -> Result<Vec<PathBuf>, String> {
    let entries =
        std::fs::read_dir(dir).map_err(|e| format!("{}: cannot list: {e}", dir.display()))?;
    let mut files: Vec<PathBuf> = entries
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort_by(|a, b| a.file_name().cmp(&b.file_name()));
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_rejects() {
        assert_eq!("2/5".parse(), Ok(Shard { index: 2, count: 5 }));
        assert_eq!("0/1".parse(), Ok(Shard::ALL));
        for bad in ["5/5", "1/0", "-1/3", "a/b", "3", "", "1/2/3"] {
            let e = bad.parse::<Shard>().unwrap_err();
            assert!(e.to_string().contains(&format!("{bad:?}")), "{e}");
        }
    }

    #[test]
    fn shards_partition_the_list_evenly() {
        let items: Vec<usize> = (0..23).collect();
        let n = 4;
        let mut seen = Vec::new();
        for i in 0..n {
            let part = Shard { index: i, count: n }.select(&items);
            assert!(part.len() == 5 || part.len() == 6, "{}", part.len());
            assert!(part.iter().all(|&&k| k % n == i));
            seen.extend(part.into_iter().copied());
        }
        seen.sort();
        assert_eq!(seen, items);
        assert_eq!(Shard::ALL.select(&items).len(), 23);
    }

    #[test]
    fn scenario_files_are_sorted_tomls_only() {
        let d = std::env::temp_dir().join(format!("fw-exp-shard-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(d.join("sub.toml")).unwrap();
        for f in ["b.toml", "a.toml", "c.txt", "10.toml"] {
            std::fs::write(d.join(f), "").unwrap();
        }
        let names: Vec<String> = scenario_files(&d)
            .unwrap()
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, ["10.toml", "a.toml", "b.toml"]);
        assert!(scenario_files(&d.join("nope"))
            .unwrap_err()
            .contains("nope"));
        let _ = std::fs::remove_dir_all(d);
    }
}
