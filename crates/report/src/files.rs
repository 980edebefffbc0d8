//! `--svg DIR`: each figure as its own `.svg` file, all written before any is put in place.
//!
//! A figure folder may hold the user's own files: a file there is replaced or removed only
//! when motordiag wrote it (its first line is [`FIGURE_MARK`]); any other file a figure would
//! replace is an error naming it, before anything is written, and one it would remove stays.

use std::io::{Read as _, Write};
use std::path::{Path, PathBuf};

use motordiag_output::AtomicFile;

use super::figures::Svg;
use super::ReportError;

/// The first line of every figure file written here: what marks a file in a figure folder as
/// one motordiag may replace, or remove when a later log has no such figure.
pub const FIGURE_MARK: &str =
    "<!-- written by motordiag: a later run may replace or remove this figure -->\n";

/// Writes each `(name, figure)` to `dir/name.svg` and returns the paths, in order: a
/// failure while writing leaves none of them (see [`stage_svg_files`]); the renames into
/// place come last, one by one.
///
/// # Errors
/// As [`stage_svg_files`], and a failed rename into place.
pub fn write_svg_files(dir: &Path, figures: &[(&str, &Svg)]) -> Result<Vec<PathBuf>, ReportError> {
    stage_svg_files(dir, figures)?.commit()
}

/// Figures written whole to temporary files beside their targets, not yet in place:
/// [`commit`](Self::commit) renames them all (and removes the earlier figures this run
/// has none of); dropping it uncommitted deletes them, and the folders [`stage_svg_files`]
/// created when they are still empty.
#[derive(Debug)]
pub struct StagedSvgFiles {
    files: Vec<AtomicFile>,
    /// Earlier figures of ours to remove on commit (figures this page does not draw).
    stale: Vec<PathBuf>,
    /// Folders made for the figures, innermost first.
    created: Vec<PathBuf>,
}

impl StagedSvgFiles {
    /// The target paths, in order.
    pub fn paths(&self) -> Vec<PathBuf> {
        self.files
            .iter()
            .map(|f| f.target().to_path_buf())
            .collect()
    }

    /// Renames every figure into place, removes the earlier figures given as stale (those
    /// motordiag wrote), and returns the paths, in order.
    ///
    /// # Errors
    /// A failed sync, rename or removal (with the path): the figures renamed before it stay
    /// in place, the ones not yet renamed are deleted.
    pub fn commit(mut self) -> Result<Vec<PathBuf>, ReportError> {
        let paths = self.paths();
        for file in std::mem::take(&mut self.files) {
            let path = file.target().to_path_buf();
            file.commit()
                .map_err(|source| ReportError::PlaceFigure { path, source })?;
        }
        self.created.clear();
        for old in std::mem::take(&mut self.stale) {
            // Checked again: only a regular file (not a link) that motordiag wrote goes.
            if is_removable_figure(&old) {
                std::fs::remove_file(&old).map_err(|source| ReportError::RemoveFigure {
                    path: old.clone(),
                    source,
                })?;
            }
        }
        Ok(paths)
    }
}

impl Drop for StagedSvgFiles {
    fn drop(&mut self) {
        // The temporary files go first (AtomicFile's drop), then the folders left empty.
        self.files.clear();
        for dir in &self.created {
            if std::fs::remove_dir(dir).is_err() {
                break;
            }
        }
    }
}

/// Writes each `(name, figure)` to a temporary file beside `dir/name.svg` (see
/// [`AtomicFile`]), so that a failure part way (a full disk) leaves no figure of this call
/// behind and no existing file changed. `dir` is created if missing (and removed again when
/// the staged files are dropped uncommitted and it is empty). All names, and every file a
/// figure would replace, are checked before anything is written.
///
/// # Errors
/// A name that is not a plain `[A-Za-z0-9_-]+` stem ([`ReportError::BadFileName`]), two
/// figures with the same name, a file in the way that motordiag did not write
/// ([`ReportError::NotOurFigure`]), or an I/O failure (with the path).
pub fn stage_svg_files(
    dir: &Path,
    figures: &[(&str, &Svg)],
) -> Result<StagedSvgFiles, ReportError> {
    stage_beside(dir, figures, &[], &[], &[])
}

/// [`stage_svg_files`], and also: `stale` names figures this page does not draw, whose
/// earlier files (when motordiag wrote them) [`StagedSvgFiles::commit`] removes; no
/// figure, stale figure or `other_outputs` path may be one of `inputs` or another output
/// (checked once the folder exists, before anything is written).
pub(crate) fn stage_beside(
    dir: &Path,
    figures: &[(&str, &Svg)],
    stale: &[&str],
    inputs: &[&Path],
    other_outputs: &[&Path],
) -> Result<StagedSvgFiles, ReportError> {
    let names: Vec<&str> = figures
        .iter()
        .map(|(n, _)| *n)
        .chain(stale.iter().copied())
        .collect();
    for (i, name) in names.iter().enumerate() {
        let plain = !name.is_empty()
            && name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
        if !plain {
            return Err(ReportError::BadFileName {
                name: (*name).to_owned(),
            });
        }
        if names[..i].contains(name) {
            return Err(ReportError::DuplicateFileName {
                name: (*name).to_owned(),
            });
        }
    }
    let created = dir
        .ancestors()
        .take_while(|p| !p.as_os_str().is_empty() && std::fs::symlink_metadata(p).is_err())
        .map(Path::to_path_buf)
        .collect();
    let mut staged = StagedSvgFiles {
        files: Vec::with_capacity(figures.len()),
        stale: stale
            .iter()
            .map(|name| dir.join(format!("{name}.svg")))
            .collect(),
        created,
    };
    std::fs::create_dir_all(dir).map_err(|source| ReportError::CreateFigureFolder {
        path: dir.to_path_buf(),
        source,
    })?;
    let targets: Vec<PathBuf> = figures
        .iter()
        .map(|(name, _)| dir.join(format!("{name}.svg")))
        .collect();
    // With the folder in place, outputs inside it that do not exist yet have an identity too
    // (`-o figs/locus.svg --svg figs` names one new file twice).
    let outputs: Vec<&Path> = other_outputs
        .iter()
        .copied()
        .chain(targets.iter().map(PathBuf::as_path))
        .chain(staged.stale.iter().map(PathBuf::as_path))
        .collect();
    motordiag_output::check_distinct(inputs, &outputs)?;
    for target in &targets {
        check_replaceable(target)?;
    }
    for ((_, svg), target) in figures.iter().zip(&targets) {
        let io = |source| ReportError::WriteFigure {
            path: target.clone(),
            source,
        };
        let mut file = AtomicFile::create(target).map_err(|source| ReportError::PlaceFigure {
            path: target.clone(),
            source,
        })?;
        file.file().write_all(FIGURE_MARK.as_bytes()).map_err(io)?;
        file.file().write_all(svg.as_str().as_bytes()).map_err(io)?;
        file.file().flush().map_err(io)?;
        staged.files.push(file);
    }
    Ok(staged)
}

/// Whether the regular file at `path` begins with [`FIGURE_MARK`] (never opens anything but
/// a regular file: a FIFO would block).
fn has_mark(path: &Path) -> Result<bool, std::io::Error> {
    let mut head = Vec::with_capacity(FIGURE_MARK.len());
    std::fs::File::open(path)?
        .take(FIGURE_MARK.len() as u64)
        .read_to_end(&mut head)?;
    Ok(head == FIGURE_MARK.as_bytes())
}

/// A figure may be written at `target`: nothing is there, or a file motordiag wrote (a
/// link is followed: its target is what gets replaced).
fn check_replaceable(target: &Path) -> Result<(), ReportError> {
    let found = match std::fs::metadata(target) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(source) => {
            return Err(ReportError::LookAtFigure {
                path: target.to_path_buf(),
                source,
            })
        }
        Ok(m) if m.is_dir() => "a folder",
        Ok(m) if !m.is_file() => "a special file (a FIFO, a device or a socket)",
        Ok(_) => match has_mark(target) {
            Ok(true) => return Ok(()),
            Ok(false) => "a file motordiag did not write (or wrote before its figures carried their mark, 2026-12-22)",
            Err(source) => {
                return Err(ReportError::ReadFigure {
                    path: target.to_path_buf(),
                    source,
                })
            }
        },
    };
    Err(ReportError::NotOurFigure {
        path: target.to_path_buf(),
        found,
    })
}

/// An earlier figure that may go: a regular file (not a link) that motordiag wrote.
fn is_removable_figure(path: &Path) -> bool {
    std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_file())
        && has_mark(path).unwrap_or(false)
}

#[cfg(test)]
mod tests {
    use super::super::{modulus_svg, TimeSeries};
    use super::*;

    fn figure() -> Svg {
        modulus_svg(
            &TimeSeries {
                t_s: vec![0.0, 0.1, 0.2],
                values: vec![1.0, 1.1, 1.0],
            },
            None,
        )
        .expect("a three-point modulus draws")
    }

    #[test]
    fn writes_each_figure_whole_and_leaves_no_temporary_file() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("figs");
        let svg = figure();
        let paths = write_svg_files(&out, &[("modulus", &svg), ("modulus-2", &svg)]).unwrap();
        assert_eq!(
            paths,
            vec![out.join("modulus.svg"), out.join("modulus-2.svg")]
        );
        let marked = format!("{FIGURE_MARK}{}", svg.as_str());
        for p in &paths {
            assert_eq!(std::fs::read_to_string(p).unwrap(), marked);
        }
        let names: Vec<String> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names.len(), 2, "{names:?}");
        // An earlier figure of ours is replaced.
        let earlier = format!("{FIGURE_MARK}<svg/>");
        std::fs::write(out.join("modulus.svg"), &earlier).unwrap();
        write_svg_files(&out, &[("modulus", &svg)]).unwrap();
        assert_eq!(
            std::fs::read_to_string(out.join("modulus.svg")).unwrap(),
            marked
        );
    }

    #[test]
    fn a_figure_never_replaces_a_file_motordiag_did_not_write() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let svg = figure();
        std::fs::write(d.join("b.svg"), "the user's own drawing").unwrap();
        std::fs::create_dir(d.join("c.svg")).unwrap();
        for (name, found) in [("b", "a file motordiag did not write"), ("c", "a folder")] {
            let e = write_svg_files(d, &[("a", &svg), (name, &svg)]).unwrap_err();
            let text = e.to_string();
            assert!(
                text.contains(&format!("{name}.svg is {found}")) && text.contains("--svg"),
                "{text}"
            );
        }
        assert!(
            !d.join("a.svg").exists(),
            "nothing written before the check"
        );
        assert_eq!(
            std::fs::read_to_string(d.join("b.svg")).unwrap(),
            "the user's own drawing"
        );
        #[cfg(unix)]
        {
            let made = std::process::Command::new("mkfifo")
                .arg(d.join("f.svg"))
                .status()
                .is_ok_and(|s| s.success());
            assert!(made, "mkfifo makes a FIFO");
            let e = write_svg_files(d, &[("f", &svg)]).unwrap_err();
            assert!(e.to_string().contains("f.svg is a special file"), "{e}");
        }
    }

    #[test]
    fn only_earlier_figures_of_ours_are_removed_as_stale() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let svg = figure();
        std::fs::write(d.join("ours.svg"), format!("{FIGURE_MARK}<svg/>")).unwrap();
        std::fs::write(d.join("mine.svg"), "the user's").unwrap();
        stage_beside(d, &[("a", &svg)], &["ours", "mine", "absent"], &[], &[])
            .unwrap()
            .commit()
            .unwrap();
        assert!(!d.join("ours.svg").exists());
        assert_eq!(
            std::fs::read_to_string(d.join("mine.svg")).unwrap(),
            "the user's"
        );
        assert!(d.join("a.svg").exists());
    }

    #[test]
    fn no_figure_written_or_removed_is_an_input_or_another_output() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let svg = figure();
        let input = d.join("figs").join("phasors.svg");
        std::fs::create_dir(d.join("figs")).unwrap();
        std::fs::write(&input, format!("{FIGURE_MARK}an input after all")).unwrap();
        let figs = d.join("figs");
        // As a figure written, and as a stale one removed.
        let e = stage_beside(&figs, &[("phasors", &svg)], &[], &[&input], &[]).unwrap_err();
        assert!(e.to_string().contains("same file as the input"), "{e}");
        let e = stage_beside(&figs, &[("a", &svg)], &["phasors"], &[&input], &[]).unwrap_err();
        assert!(e.to_string().contains("same file as the input"), "{e}");
        assert!(input.exists());
        // The page in the figure folder, under a figure's name, the folder new.
        let new = d.join("new");
        let page = new.join("locus.svg");
        let e = stage_beside(&new, &[("locus", &svg)], &[], &[], &[&page]).unwrap_err();
        assert!(e.to_string().contains("are the same file"), "{e}");
        assert!(!new.exists(), "the folder made for the figures is gone");
    }

    #[test]
    fn rejects_path_like_and_duplicate_names_before_writing() {
        let dir = tempfile::tempdir().unwrap();
        let svg = figure();
        for bad in ["../evil", "a/b", "", "x.svg", "with space"] {
            let e = write_svg_files(dir.path(), &[("ok", &svg), (bad, &svg)]).unwrap_err();
            assert!(e.to_string().contains("plain file stem"), "{bad}: {e}");
        }
        let e = write_svg_files(dir.path(), &[("a", &svg), ("a", &svg)]).unwrap_err();
        assert!(e.to_string().contains("two figures"), "{e}");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn a_failed_figure_leaves_none_of_them_and_no_folder() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("new").join("figs");
        let svg = figure();
        // The third figure's name is a link into a folder that does not exist: creating it
        // fails after two figures were written.
        let old = dir.path().join("old");
        std::fs::create_dir_all(&old).unwrap();
        #[cfg(unix)]
        std::os::unix::fs::symlink("nowhere/c.svg", old.join("c.svg")).unwrap();
        #[cfg(not(unix))]
        std::fs::create_dir(old.join("c.svg")).unwrap();
        let mine = format!("{FIGURE_MARK}mine");
        std::fs::write(old.join("a.svg"), &mine).unwrap();
        let figs = [("a", &svg), ("b", &svg), ("c", &svg), ("d", &svg)];
        let e = write_svg_files(&old, &figs).unwrap_err();
        assert!(e.to_string().contains("c.svg"), "{e}");
        let mut names: Vec<String> = std::fs::read_dir(&old)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert_eq!(names, ["a.svg", "c.svg"]);
        assert_eq!(std::fs::read_to_string(old.join("a.svg")).unwrap(), mine);
        // Staged and dropped: nothing, not even the folders it made.
        let staged = stage_svg_files(&out, &figs).unwrap();
        assert_eq!(staged.paths().len(), 4);
        drop(staged);
        assert!(!dir.path().join("new").exists());
    }

    #[test]
    fn an_unwritable_directory_is_an_error_with_the_path() {
        let dir = tempfile::tempdir().unwrap();
        let blocker = dir.path().join("file");
        std::fs::write(&blocker, "not a directory").unwrap();
        let e = write_svg_files(&blocker.join("sub"), &[("a", &figure())]).unwrap_err();
        assert!(e.to_string().contains("file/sub"), "{e}");
    }
}
