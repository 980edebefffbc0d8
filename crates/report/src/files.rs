//! `--svg DIR`: each figure as its own `.svg` file.

use std::io::Write;
use std::path::{Path, PathBuf};

use super::figures::Svg;
use super::ReportError;

/// Writes each `(name, figure)` to `dir/name.svg` and returns the paths, in order.
///
/// Each file is written to a temporary file in `dir` (`.name.svg.<pid>.tmp`), flushed to
/// disk and renamed over the target, so a reader never sees half a figure and an existing
/// file is replaced only by a complete one. `dir` is created if missing. All names are
/// checked before anything is written.
///
/// # Errors
/// A name that is not a plain `[A-Za-z0-9_-]+` stem ([`ReportError::BadFileName`]), two
/// figures with the same name, or an I/O failure (with the path).
pub fn write_svg_files(dir: &Path, figures: &[(&str, &Svg)]) -> Result<Vec<PathBuf>, ReportError> {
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
    std::fs::create_dir_all(dir).map_err(|source| ReportError::Io {
        context: format!("creating the figure directory {}", dir.display()),
        source,
    })?;
    let mut written = Vec::with_capacity(figures.len());
    for (name, svg) in figures {
        let target = dir.join(format!("{name}.svg"));
        let temp = dir.join(format!(".{name}.svg.{}.tmp", std::process::id()));
        let result = write_then_rename(&temp, &target, svg.as_str().as_bytes());
        if result.is_err() {
            // Best effort: do not leave a partial temporary file behind.
            let _ = std::fs::remove_file(&temp);
        }
        result.map_err(|source| ReportError::Io {
            context: format!("writing figure {}", target.display()),
            source,
        })?;
        written.push(target);
    }
    Ok(written)
}

fn write_then_rename(temp: &Path, target: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut file = std::fs::File::create(temp)?;
    file.write_all(bytes)?;
    file.sync_all()?;
    drop(file);
    std::fs::rename(temp, target)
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
    fn an_unwritable_directory_is_an_error_with_the_path() {
        let dir = tempfile::tempdir().unwrap();
        let blocker = dir.path().join("file");
        std::fs::write(&blocker, "not a directory").unwrap();
        let e = write_svg_files(&blocker.join("sub"), &[("a", &figure())]).unwrap_err();
        assert!(e.to_string().contains("file/sub"), "{e}");
    }
}
