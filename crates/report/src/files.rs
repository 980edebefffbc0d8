//! `--svg DIR`: each figure as its own `.svg` file, all written before any is put in place.

use std::io::Write;
use std::path::{Path, PathBuf};

use motordiag_log::AtomicFile;

use super::figures::Svg;
use super::ReportError;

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
/// [`commit`](Self::commit) renames them all; dropping it uncommitted deletes them, and the
/// folders [`stage_svg_files`] created when they are still empty.
#[derive(Debug)]
pub struct StagedSvgFiles {
    files: Vec<AtomicFile>,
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

    /// Renames every figure into place and returns the paths, in order.
    ///
    /// # Errors
    /// A failed sync or rename (with the path): the figures renamed before it stay in place,
    /// the ones not yet renamed are deleted.
    pub fn commit(mut self) -> Result<Vec<PathBuf>, ReportError> {
        let paths = self.paths();
        for file in std::mem::take(&mut self.files) {
            let target = file.target().to_path_buf();
            file.commit().map_err(|e| ReportError::Io {
                context: format!("writing figure {}", target.display()),
                source: std::io::Error::other(e),
            })?;
        }
        self.created.clear();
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
/// the staged files are dropped uncommitted and it is empty). All names are checked before
/// anything is written.
///
/// # Errors
/// A name that is not a plain `[A-Za-z0-9_-]+` stem ([`ReportError::BadFileName`]), two
/// figures with the same name, or an I/O failure (with the path).
pub fn stage_svg_files(
    dir: &Path,
    figures: &[(&str, &Svg)],
) -> Result<StagedSvgFiles, ReportError> {
    for (i, (name, _)) in figures.iter().enumerate() {
        let plain = !name.is_empty()
            && name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
        if !plain {
            return Err(ReportError::BadFileName {
                name: (*name).to_owned(),
            });
        }
        if figures[..i].iter().any(|(other, _)| other == name) {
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
        created,
    };
    std::fs::create_dir_all(dir).map_err(|source| ReportError::Io {
        context: format!("creating the figure directory {}", dir.display()),
        source,
    })?;
    for (name, svg) in figures {
        let target = dir.join(format!("{name}.svg"));
        let io = |source| ReportError::Io {
            context: format!("writing figure {}", target.display()),
            source,
        };
        let mut file = AtomicFile::create(&target).map_err(|e| io(std::io::Error::other(e)))?;
        file.file().write_all(svg.as_str().as_bytes()).map_err(io)?;
        file.file().flush().map_err(io)?;
        staged.files.push(file);
    }
    Ok(staged)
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
        for p in &paths {
            assert_eq!(std::fs::read_to_string(p).unwrap(), svg.as_str());
        }
        let names: Vec<String> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names.len(), 2, "{names:?}");
        // Overwriting replaces the file.
        std::fs::write(out.join("modulus.svg"), "old").unwrap();
        write_svg_files(&out, &[("modulus", &svg)]).unwrap();
        assert_eq!(
            std::fs::read_to_string(out.join("modulus.svg")).unwrap(),
            svg.as_str()
        );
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
        // The third figure's name is taken by a folder: creating it fails after two
        // figures were written.
        std::fs::create_dir_all(dir.path().join("old")).unwrap();
        std::fs::create_dir(dir.path().join("old").join("c.svg")).unwrap();
        std::fs::write(dir.path().join("old").join("a.svg"), "mine").unwrap();
        let figs = [("a", &svg), ("b", &svg), ("c", &svg), ("d", &svg)];
        let e = write_svg_files(&dir.path().join("old"), &figs).unwrap_err();
        assert!(e.to_string().contains("c.svg"), "{e}");
        let mut names: Vec<String> = std::fs::read_dir(dir.path().join("old"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert_eq!(names, ["a.svg", "c.svg"]);
        assert_eq!(
            std::fs::read_to_string(dir.path().join("old").join("a.svg")).unwrap(),
            "mine"
        );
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
