//! Waiting for files to change on disk (`--watch`): a [`Watch`] over files and directory trees,
//! and [`Watch::wait`], which blocks until one of them changes or the caller says stop.
//!
//! A file is watched through its directory (not recursively), never by itself, and its events
//! are picked by path: an editor that saves by writing a temporary file and renaming it over the
//! original replaces the file, and a watch on the file itself would stay with the old one. A
//! file need not exist (it may be created later), its directory must. A tree is watched
//! recursively. A burst of events (a save is a truncation and writes, or a create, writes and a
//! rename) is one change: [`Watch::wait`] returns once the watched paths have been quiet for
//! [`QUIET`]. Reading a file is not a change (its open and close events are not counted), so a
//! command that reads what it watches does not wake itself.

use notify::event::{AccessKind, AccessMode};
use notify::{Event, EventKind, RecursiveMode, Watcher as _};
use std::path::{Component, Path, PathBuf};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

/// How long the watched paths stay quiet after a change before [`Watch::wait`] returns it.
pub const QUIET: Duration = Duration::from_millis(100);

/// How often [`Watch::wait`] asks its `stop` whether to return.
pub const POLL: Duration = Duration::from_millis(50);

/// The longest a stream of changes (a file written for seconds) holds back [`Watch::wait`].
const BURST: Duration = Duration::from_secs(1);

/// What to watch.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Target {
    /// A file: written, created, removed, or replaced by a rename. Its directory must exist.
    File(PathBuf),
    /// A directory and the files below it, at any depth, whose extension is one of
    /// `extensions` (and names without an extension: a directory moved in or out); hidden
    /// names (`.kick.xml.swp`, `.git/`) are skipped.
    Tree { root: PathBuf, extensions: Vec<String> },
}

/// Why a watch could not be set up or went wrong.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A path to watch cannot be found or watched (a missing directory, the system's limit of
    /// watches).
    #[error("cannot watch `{}`: {message}", path.display())]
    Watch { path: PathBuf, message: String },
    /// The system's watch could not be made, or failed while waiting.
    #[error("watching the files failed: {0}")]
    Failed(String),
}

/// A watched file: as named, and the paths its events come with.
struct File {
    named: PathBuf,
    seen_as: Vec<PathBuf>,
}

/// A watched tree: as named, where its events come from, and which names count.
struct Tree {
    named: PathBuf,
    root: PathBuf,
    extensions: Vec<String>,
}

/// Files and trees under watch, from [`Watch::new`] until dropped.
pub struct Watch {
    // Kept for its events: dropping it ends the watch.
    _watcher: notify::RecommendedWatcher,
    events: Receiver<notify::Result<Event>>,
    files: Vec<File>,
    trees: Vec<Tree>,
}

impl Watch {
    /// Starts watching `targets`. Changes from now on are reported by [`Watch::wait`], also
    /// those made before it is called.
    pub fn new(targets: &[Target]) -> Result<Watch, Error> {
        let (sender, events) = mpsc::channel();
        let mut watcher = notify::recommended_watcher(sender).map_err(|e| Error::Failed(e.to_string()))?;
        let (mut files, mut trees, mut dirs) = (Vec::new(), Vec::new(), Vec::<(PathBuf, RecursiveMode)>::new());
        let resolve = |named: &Path, dir: &Path| dir.canonicalize().map_err(|e| Error::Watch { path: named.to_path_buf(), message: e.to_string() });
        for target in targets {
            match target {
                Target::File(named) => {
                    let Some(name) = named.file_name() else {
                        return Err(Error::Watch { path: named.clone(), message: "not a file name".into() });
                    };
                    let dir = resolve(named, named.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new(".")))?;
                    let mut seen_as = vec![dir.join(name)];
                    // A link is also watched where it points: an edit of the file it names.
                    if let Ok(real) = named.canonicalize() {
                        if !seen_as.contains(&real) {
                            seen_as.push(real);
                        }
                    }
                    for path in &seen_as {
                        if let Some(dir) = path.parent() {
                            dirs.push((dir.to_path_buf(), RecursiveMode::NonRecursive));
                        }
                    }
                    files.push(File { named: named.clone(), seen_as });
                }
                Target::Tree { root, extensions } => {
                    let real = resolve(root, root)?;
                    dirs.push((real.clone(), RecursiveMode::Recursive));
                    trees.push(Tree { named: root.clone(), root: real, extensions: extensions.clone() });
                }
            }
        }
        // A directory once, recursively if any target needs it (`Recursive` sorts first).
        dirs.sort();
        dirs.dedup_by(|later, first| later.0 == first.0);
        for (dir, mode) in &dirs {
            watcher.watch(dir, *mode).map_err(|e| Error::Watch { path: dir.clone(), message: e.to_string() })?;
        }
        Ok(Watch { _watcher: watcher, events, files, trees })
    }

    /// Blocks until a watched path changes and then stays quiet for [`QUIET`], and returns it
    /// (as it was named: a file, or the file or directory below a tree that changed; the first
    /// of a burst). Returns `None` as soon as `stop` says so (it is asked every [`POLL`]).
    pub fn wait(&mut self, stop: &dyn Fn() -> bool) -> Result<Option<PathBuf>, Error> {
        let mut changed: Option<(PathBuf, Instant, Instant)> = None;
        loop {
            if stop() {
                return Ok(None);
            }
            let timeout = match &changed {
                None => POLL,
                Some((_, first, last)) => {
                    let (quiet, burst) = (QUIET.saturating_sub(last.elapsed()), BURST.saturating_sub(first.elapsed()));
                    if quiet.is_zero() || burst.is_zero() {
                        return Ok(changed.map(|(path, _, _)| path));
                    }
                    quiet.min(burst).min(POLL)
                }
            };
            match self.events.recv_timeout(timeout) {
                Ok(Ok(event)) => {
                    if let Some(path) = self.changed(&event) {
                        let now = Instant::now();
                        match &mut changed {
                            None => changed = Some((path, now, now)),
                            Some((_, _, last)) => *last = now,
                        }
                    }
                }
                Ok(Err(e)) => return Err(Error::Failed(e.to_string())),
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => return Err(Error::Failed("the system's watch ended".into())),
            }
        }
    }

    /// The watched path `event` changes, if any (as named).
    fn changed(&self, event: &Event) -> Option<PathBuf> {
        if event.need_rescan() {
            // Events were lost: anything may have changed.
            return self.files.first().map(|f| f.named.clone()).or_else(|| self.trees.first().map(|t| t.named.clone()));
        }
        let counts = match event.kind {
            EventKind::Create(_) | EventKind::Modify(_) | EventKind::Remove(_) | EventKind::Any => true,
            EventKind::Access(AccessKind::Close(AccessMode::Write)) => true,
            EventKind::Access(_) | EventKind::Other => false,
        };
        if !counts {
            return None;
        }
        event.paths.iter().find_map(|path| {
            let file = self.files.iter().find(|f| f.seen_as.contains(path)).map(|f| f.named.clone());
            file.or_else(|| self.trees.iter().find_map(|t| t.below(path)))
        })
    }
}

impl Tree {
    /// `path` as named below the tree, if it is in the tree and counts.
    fn below(&self, path: &Path) -> Option<PathBuf> {
        let rel = path.strip_prefix(&self.root).ok()?;
        let hidden = rel.components().any(|c| matches!(c, Component::Normal(n) if n.to_string_lossy().starts_with('.')));
        let counts = match rel.extension() {
            None => true,
            Some(x) => self.extensions.iter().any(|e| x == e.as_str()),
        };
        (!hidden && counts).then(|| self.named.join(rel))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fs;

    /// A scratch directory of this test process, removed when dropped.
    struct Scratch(PathBuf);

    impl Scratch {
        fn new(name: &str) -> Scratch {
            let dir = std::env::temp_dir().join(format!("mdlc-watch-test-{}-{name}", std::process::id()));
            let _ = fs::remove_dir_all(&dir);
            fs::create_dir_all(&dir).unwrap();
            Scratch(dir)
        }
    }

    impl Drop for Scratch {
        fn drop(&mut self) {
            let _ = fs::remove_dir_all(&self.0);
        }
    }

    /// A `stop` that says stop after `limit`.
    fn after(limit: Duration) -> impl Fn() -> bool {
        let start = Instant::now();
        move || start.elapsed() > limit
    }

    fn file(path: &Path) -> Vec<Target> {
        vec![Target::File(path.to_path_buf())]
    }

    #[test]
    fn a_file_written_in_place_is_a_change_of_it() {
        let dir = Scratch::new("write");
        let kick = dir.0.join("kick.xml");
        fs::write(&kick, "old").unwrap();
        let mut watch = Watch::new(&file(&kick)).unwrap();
        fs::write(&kick, "new").unwrap();
        assert_eq!(watch.wait(&after(Duration::from_secs(10))).unwrap(), Some(kick));
    }

    #[test]
    fn a_file_replaced_by_a_rename_is_a_change_of_it_and_of_no_other() {
        let dir = Scratch::new("rename");
        let (kick, walk) = (dir.0.join("kick.xml"), dir.0.join("walk.xml"));
        fs::write(&kick, "old").unwrap();
        let mut watch = Watch::new(&file(&kick)).unwrap();
        // As editors save: a temporary file, renamed over the original.
        let temp = dir.0.join("kick.xml.tmp");
        fs::write(&temp, "new").unwrap();
        fs::rename(&temp, &kick).unwrap();
        assert_eq!(watch.wait(&after(Duration::from_secs(10))).unwrap(), Some(kick.clone()));
        // The file replaced is watched as well as the one before.
        fs::write(&kick, "newer").unwrap();
        assert_eq!(watch.wait(&after(Duration::from_secs(10))).unwrap(), Some(kick));
        fs::write(&walk, "another file").unwrap();
        fs::write(&temp, "a temporary file").unwrap();
        assert_eq!(watch.wait(&after(Duration::from_millis(300))).unwrap(), None);
    }

    #[test]
    fn reading_a_watched_file_is_no_change() {
        let dir = Scratch::new("read");
        let kick = dir.0.join("kick.xml");
        fs::write(&kick, "text").unwrap();
        let mut watch = Watch::new(&file(&kick)).unwrap();
        assert_eq!(fs::read_to_string(&kick).unwrap(), "text");
        assert_eq!(watch.wait(&after(Duration::from_millis(300))).unwrap(), None);
    }

    #[test]
    fn a_file_that_does_not_exist_yet_is_watched_until_it_is_created_and_a_missing_directory_is_refused() {
        let dir = Scratch::new("create");
        let kick = dir.0.join("kick.xml");
        let mut watch = Watch::new(&file(&kick)).unwrap();
        fs::write(&kick, "new").unwrap();
        assert_eq!(watch.wait(&after(Duration::from_secs(10))).unwrap(), Some(kick));
        let missing = dir.0.join("no/such/kick.xml");
        let e = Watch::new(&file(&missing)).err().expect("a missing directory is refused");
        assert!(e.to_string().starts_with(&format!("cannot watch `{}`: ", missing.display())), "{e}");
    }

    #[test]
    fn a_burst_of_changes_is_one_change() {
        let dir = Scratch::new("burst");
        let kick = dir.0.join("kick.xml");
        let mut watch = Watch::new(&file(&kick)).unwrap();
        for i in 0..5 {
            fs::write(&kick, format!("version {i}")).unwrap();
        }
        assert_eq!(watch.wait(&after(Duration::from_secs(10))).unwrap(), Some(kick));
        assert_eq!(watch.wait(&after(Duration::from_millis(300))).unwrap(), None);
    }

    #[test]
    fn a_tree_reports_its_behavior_files_below_it_and_skips_hidden_and_other_ones() {
        let dir = Scratch::new("tree");
        let nao = dir.0.join("nao");
        fs::create_dir_all(&nao).unwrap();
        let mut watch = Watch::new(&[Target::Tree { root: dir.0.clone(), extensions: vec!["xml".into(), "step".into()] }]).unwrap();
        fs::write(nao.join(".kick.xml.swp"), "swap").unwrap();
        fs::write(nao.join("notes.txt"), "notes").unwrap();
        assert_eq!(watch.wait(&after(Duration::from_millis(300))).unwrap(), None);
        fs::write(nao.join("kick.step"), "new").unwrap();
        assert_eq!(watch.wait(&after(Duration::from_secs(10))).unwrap(), Some(nao.join("kick.step")));
    }

    #[test]
    fn stop_ends_a_wait_with_nothing_changed() {
        let dir = Scratch::new("stop");
        let mut watch = Watch::new(&file(&dir.0.join("kick.xml"))).unwrap();
        assert_eq!(watch.wait(&|| true).unwrap(), None);
    }
}
