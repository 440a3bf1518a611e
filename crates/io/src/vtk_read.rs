//! Reading back what [`crate::vtk`] writes: the entries of a `.pvd` collection and a point
//! array of a `.vtp` frame (for plots and post-processing).
use std::path::{Path, PathBuf};

use vtkio::model::{Attribute, DataSet, Piece, Vtk};

use crate::{IoError, Result};

/// One `<DataSet timestep=".." file=".."/>` entry of a `.pvd` collection.
#[derive(Debug, Clone, PartialEq)]
pub struct PvdEntry {
    /// Output time \[s\].
    pub time: f64,
    /// The data file, resolved against the `.pvd`'s folder.
    pub file: PathBuf,
}

/// Reads the entries of the `.pvd` collection at `path`, in file order.
///
/// An entry without a finite `timestep` or without `file` is an error naming its line.
pub fn read_pvd(path: &Path) -> Result<Vec<PvdEntry>> {
    let text = std::fs::read_to_string(path).map_err(|e| IoError::os(path, e))?;
    if !text.contains("<VTKFile") || !text.contains("Collection") {
        return Err(IoError::format(
            path,
            "not a VTK collection (no <VTKFile type=\"Collection\">)",
        ));
    }
    let folder = path.parent().unwrap_or(Path::new("."));
    let mut entries = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if !line.trim_start().starts_with("<DataSet") {
            continue;
        }
        let located = |reason: String| IoError::format(path, format!("line {}: {reason}", i + 1));
        let time = attribute(line, "timestep")
            .ok_or_else(|| located("<DataSet> without a timestep".into()))?;
        let time: f64 = time
            .parse()
            .ok()
            .filter(|t: &f64| t.is_finite())
            .ok_or_else(|| located(format!("timestep `{time}` is not a finite number")))?;
        let file =
            attribute(line, "file").ok_or_else(|| located("<DataSet> without a file".into()))?;
        entries.push(PvdEntry {
            time,
            file: folder.join(unescape(file)),
        });
    }
    Ok(entries)
}

/// The value of `name="..."` in an XML tag written on one line.
fn attribute<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let start = tag.find(&format!(" {name}=\""))? + name.len() + 3;
    let len = tag[start..].find('"')?;
    Some(&tag[start..start + len])
}

/// Undoes the XML escaping of an attribute value.
fn unescape(text: &str) -> String {
    text.replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&")
}

/// Reads the 3-component point array `name` (e.g. `velocity` \[m/s\]) of the `.vtp` frame at
/// `path`; a missing array, a different component count or a non-PolyData file is an error.
pub fn read_vtp_point_vectors(path: &Path, name: &str) -> Result<Vec<[f64; 3]>> {
    let bytes = std::fs::read(path).map_err(|e| IoError::os(path, e))?;
    let vtk = Vtk::parse_xml(bytes.as_slice())
        .map_err(|e| IoError::format(path, format!("not a readable VTK XML file: {e}")))?;
    let DataSet::PolyData { pieces, .. } = vtk.data else {
        return Err(IoError::format(path, "not a PolyData (.vtp) file"));
    };
    let Some(Piece::Inline(piece)) = pieces.into_iter().next() else {
        return Err(IoError::format(path, "no inline piece"));
    };
    let array = piece.data.point.into_iter().find_map(|a| match a {
        Attribute::DataArray(d) if d.name == name => Some(d),
        _ => None,
    });
    let array = array.ok_or_else(|| IoError::format(path, format!("no point array `{name}`")))?;
    if array.num_comp() != 3 {
        return Err(IoError::format(
            path,
            format!(
                "point array `{name}` has {} components, expected 3",
                array.num_comp()
            ),
        ));
    }
    let values: Vec<f64> = array
        .data
        .cast_into()
        .ok_or_else(|| IoError::format(path, format!("point array `{name}` is not numeric")))?;
    Ok(values.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::TempDir;
    use crate::vtk::{write_points_vtp, NamedField, PvdSeries};

    #[test]
    fn frames_and_collections_read_back_bit_for_bit() {
        let dir = TempDir::new("vtk-read");
        let points = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]];
        let velocity = [[0.1, -2.0, 1.0 / 3.0], [0.0, 0.0, -9.81]];
        write_points_vtp(
            &dir.path().join("a b.vtp"),
            &points,
            &[NamedField::vector("velocity", &velocity)],
        )
        .unwrap();
        let mut pvd = PvdSeries::new(dir.path().join("p.pvd")).unwrap();
        pvd.push(0.0, "a b.vtp").unwrap();
        pvd.push(1.0e-3, "c&d.vtp").unwrap();
        let entries = read_pvd(&dir.path().join("p.pvd")).unwrap();
        assert_eq!(entries.len(), 2);
        assert_eq!(entries[1].time, 1.0e-3);
        assert_eq!(entries[1].file, dir.path().join("c&d.vtp"));
        let back = read_vtp_point_vectors(&entries[0].file, "velocity").unwrap();
        assert_eq!(back, velocity);
        let missing = read_vtp_point_vectors(&entries[0].file, "force").unwrap_err();
        assert!(
            missing.to_string().contains("no point array `force`"),
            "{missing}"
        );
    }
}
