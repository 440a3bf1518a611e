//! VTK XML output for ParaView: particles as PolyData (`.vtp`), meshes as UnstructuredGrid
//! (`.vtu`), and time series as a collection (`.pvd`).
//!
//! Arrays are written by `vtkio` as inline base64 binary (`Float64`, `Int64`, little endian,
//! `UInt64` headers), so values round-trip bit for bit and files stay compact.
//!
//! ```
//! use tephra_io::vtk::{write_points_vtp, NamedField, PvdSeries};
//! let dir = std::env::temp_dir().join(format!("tephra-io-doc-vtk-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! let points = [[0.0, 0.0, 0.0], [0.004, 0.0, 0.0]];
//! let radius = [0.002, 0.002];
//! write_points_vtp(&dir.join("p_0.vtp"), &points, &[NamedField::scalar("radius", &radius)])?;
//! let mut series = PvdSeries::new(dir.join("particles.pvd"))?;
//! series.push(0.0, "p_0.vtp")?;
//! # std::fs::remove_dir_all(&dir).unwrap();
//! # Ok::<(), tephra_io::IoError>(())
//! ```

use std::fs::{File, OpenOptions};
use std::io::{Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use vtkio::model::{
    Attribute, Attributes, ByteOrder, CellType, DataArray, DataSet, ElementType, IOBuffer,
    PolyDataPiece, UnstructuredGridPiece, Version, VertexNumbers, Vtk,
};

use crate::atomic::write_atomic;
use crate::num::push_f64;
use crate::{IoError, Result};

/// The values of one point or cell array, one entry per point or cell.
#[derive(Clone, Copy, Debug)]
pub enum Field<'a> {
    /// One `f64` per entry (written as `Float64`, 1 component).
    Scalar(&'a [f64]),
    /// One 3-vector per entry (written as `Float64`, 3 components).
    Vector(&'a [[f64; 3]]),
    /// One integer per entry, e.g. ids or material indices (written as `Int64`).
    Int(&'a [i64]),
}

impl Field<'_> {
    /// Number of entries.
    fn len(&self) -> usize {
        match self {
            Field::Scalar(v) => v.len(),
            Field::Vector(v) => v.len(),
            Field::Int(v) => v.len(),
        }
    }
}

/// A [`Field`] with the array name shown in ParaView.
#[derive(Clone, Copy, Debug)]
pub struct NamedField<'a> {
    /// Array name; must be non-empty, unique within its point or cell data, and free of
    /// `<>&"'`.
    pub name: &'a str,
    /// The values.
    pub data: Field<'a>,
}

impl<'a> NamedField<'a> {
    /// A scalar field.
    pub fn scalar(name: &'a str, data: &'a [f64]) -> Self {
        NamedField {
            name,
            data: Field::Scalar(data),
        }
    }

    /// A 3-vector field.
    pub fn vector(name: &'a str, data: &'a [[f64; 3]]) -> Self {
        NamedField {
            name,
            data: Field::Vector(data),
        }
    }

    /// An integer field.
    pub fn int(name: &'a str, data: &'a [i64]) -> Self {
        NamedField {
            name,
            data: Field::Int(data),
        }
    }
}

/// Cells of one VTK type with their connectivity (0-based point indices, VTK node order).
#[derive(Clone, Copy, Debug)]
pub enum Cells<'a> {
    /// Linear triangles (`VTK_TRIANGLE` = 5).
    Triangle(&'a [[u32; 3]]),
    /// Quadratic triangles (`VTK_QUADRATIC_TRIANGLE` = 22): corners, then mid-edge nodes
    /// of edges 01, 12, 20.
    QuadraticTriangle(&'a [[u32; 6]]),
    /// Linear tetrahedra (`VTK_TETRA` = 10).
    Tetra(&'a [[u32; 4]]),
    /// Quadratic tetrahedra (`VTK_QUADRATIC_TETRA` = 24): corners, then mid-edge nodes of
    /// edges 01, 12, 20, 03, 13, 23.
    QuadraticTetra(&'a [[u32; 10]]),
}

impl Cells<'_> {
    /// The VTK cell type id (5, 22, 10 or 24).
    pub fn vtk_type(&self) -> u8 {
        self.cell_type() as u8
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        match self {
            Cells::Triangle(c) => c.len(),
            Cells::QuadraticTriangle(c) => c.len(),
            Cells::Tetra(c) => c.len(),
            Cells::QuadraticTetra(c) => c.len(),
        }
    }

    /// Whether there are no cells.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The vtkio cell type.
    fn cell_type(&self) -> CellType {
        match self {
            Cells::Triangle(_) => CellType::Triangle,
            Cells::QuadraticTriangle(_) => CellType::QuadraticTriangle,
            Cells::Tetra(_) => CellType::Tetra,
            Cells::QuadraticTetra(_) => CellType::QuadraticTetra,
        }
    }

    /// Flattened connectivity.
    fn connectivity(&self) -> Vec<u64> {
        fn flat<const N: usize>(c: &[[u32; N]]) -> Vec<u64> {
            c.iter().flatten().map(|&i| u64::from(i)).collect()
        }
        match self {
            Cells::Triangle(c) => flat(c),
            Cells::QuadraticTriangle(c) => flat(c),
            Cells::Tetra(c) => flat(c),
            Cells::QuadraticTetra(c) => flat(c),
        }
    }
}

/// Writes `points` as VTK XML PolyData (`.vtp`) with one vertex cell per point, atomically.
///
/// Every field in `point_data` must have one entry per point; in ParaView, a `radius`
/// scalar drives sphere glyphs (Glyph → Sphere, Scale Array `radius`, factor 2).
pub fn write_points_vtp(path: &Path, points: &[[f64; 3]], point_data: &[NamedField]) -> Result<()> {
    let n = points.len();
    let point = attributes(path, "point", n, point_data)?;
    let piece = PolyDataPiece {
        points: flat_points(points),
        verts: Some(VertexNumbers::XML {
            connectivity: (0..n as u64).collect(),
            offsets: (1..=n as u64).collect(),
        }),
        data: Attributes {
            point,
            cell: Vec::new(),
        },
        ..Default::default()
    };
    write_vtk(path, DataSet::inline(piece))
}

/// Writes a mesh as VTK XML UnstructuredGrid (`.vtu`), atomically.
///
/// `point_data` fields have one entry per point, `cell_data` fields one per cell (e.g. the
/// pressure on each wall triangle); every connectivity index must be `< points.len()`.
pub fn write_unstructured_vtu(
    path: &Path,
    points: &[[f64; 3]],
    cells: &Cells,
    point_data: &[NamedField],
    cell_data: &[NamedField],
) -> Result<()> {
    let connectivity = cells.connectivity();
    if let Some(&bad) = connectivity.iter().find(|&&i| i >= points.len() as u64) {
        return Err(IoError::invalid(
            path,
            format!(
                "cell connectivity refers to point {bad}, but there are {} points",
                points.len()
            ),
        ));
    }
    let num_cells = cells.len();
    let nodes = connectivity.len().checked_div(num_cells).unwrap_or(0) as u64;
    let piece = UnstructuredGridPiece {
        points: flat_points(points),
        cells: vtkio::model::Cells {
            cell_verts: VertexNumbers::XML {
                connectivity,
                offsets: (1..=num_cells as u64).map(|c| c * nodes).collect(),
            },
            types: vec![cells.cell_type(); num_cells],
        },
        data: Attributes {
            point: attributes(path, "point", points.len(), point_data)?,
            cell: attributes(path, "cell", num_cells, cell_data)?,
        },
    };
    write_vtk(path, DataSet::inline(piece))
}

/// Points flattened to `x0 y0 z0 x1 ...`.
fn flat_points(points: &[[f64; 3]]) -> IOBuffer {
    points
        .iter()
        .flatten()
        .copied()
        .collect::<Vec<f64>>()
        .into()
}

/// Checks `fields` (lengths `n`, valid unique names) and converts them to vtkio attributes.
fn attributes(path: &Path, kind: &str, n: usize, fields: &[NamedField]) -> Result<Vec<Attribute>> {
    let mut out = Vec::with_capacity(fields.len());
    for (i, f) in fields.iter().enumerate() {
        if f.name.is_empty() || f.name.contains(['<', '>', '&', '"', '\'']) {
            return Err(IoError::invalid(
                path,
                format!(
                    "{kind} field name {:?} is empty or contains one of <>&\"'",
                    f.name
                ),
            ));
        }
        if fields[..i].iter().any(|g| g.name == f.name) {
            return Err(IoError::invalid(
                path,
                format!("{kind} field `{}` is given twice", f.name),
            ));
        }
        if f.data.len() != n {
            return Err(IoError::invalid(
                path,
                format!(
                    "{kind} field `{}` has {} entries, expected {n} (one per {kind})",
                    f.name,
                    f.data.len()
                ),
            ));
        }
        let (elem, data): (ElementType, IOBuffer) = match f.data {
            Field::Scalar(v) => (
                ElementType::Scalars {
                    num_comp: 1,
                    lookup_table: None,
                },
                v.to_vec().into(),
            ),
            Field::Vector(v) => (
                ElementType::Vectors,
                v.iter().flatten().copied().collect::<Vec<f64>>().into(),
            ),
            Field::Int(v) => (ElementType::Generic(1), v.to_vec().into()),
        };
        out.push(Attribute::DataArray(DataArray {
            name: f.name.to_string(),
            elem,
            data,
        }));
    }
    Ok(out)
}

/// Serialises `data` as VTK XML and writes it atomically to `path`.
fn write_vtk(path: &Path, data: DataSet) -> Result<()> {
    let vtk = Vtk {
        version: Version::new_xml(1, 0),
        title: String::new(),
        byte_order: ByteOrder::LittleEndian,
        data,
        file_path: None,
    };
    let mut bytes = Vec::new();
    vtk.write_xml(&mut bytes)
        .map_err(|e| IoError::invalid(path, format!("VTK XML encoding failed: {e}")))?;
    let bytes = with_zero_counts(bytes);
    write_atomic(path, &bytes)
}

/// `xml` with `NumberOfPoints="0"` and `NumberOfCells="0"` put back into an empty `<Piece>`
/// (vtkio 0.7 leaves zero counts out; ParaView refuses a piece without them, as a stream's
/// frame at t = 0 has no particle), and a final newline.
fn with_zero_counts(mut xml: Vec<u8>) -> Vec<u8> {
    let has = |xml: &[u8], key: &[u8]| xml.windows(key.len()).any(|w| w == key);
    let mut missing: Vec<u8> = Vec::new();
    if !has(&xml, b"NumberOfPoints=") {
        missing.extend(b" NumberOfPoints=\"0\"");
    }
    if has(&xml, b"<UnstructuredGrid") && !has(&xml, b"NumberOfCells=") {
        missing.extend(b" NumberOfCells=\"0\"");
    }
    let piece = b"<Piece";
    if let Some(at) = xml.windows(piece.len()).position(|w| w == piece) {
        let end = at + piece.len();
        xml.splice(end..end, missing);
    }
    xml.push(b'\n');
    xml
}

/// The opening of a `.pvd` collection, up to its first entry.
const PVD_HEADER: &str = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n";

/// The closing tags of a `.pvd` collection, after its last entry.
const PVD_FOOTER: &str = "  </Collection>\n</VTKFile>\n";

/// A ParaView collection file (`.pvd`) listing one data file per output time.
///
/// The file on disk is always a complete collection of the outputs pushed so far, at a cost
/// per [`push`](PvdSeries::push) that does not grow with the series: the new entry and the
/// closing tags are written in one `write` over the previous closing tags (about 100 bytes,
/// so within one page nearly always; a SIGKILL can interrupt a `write` only between pages).
/// A failed write restores the previous closing tags. [`sync`](PvdSeries::sync) makes the
/// file durable at the end of a run; a resumed run would cut the file back to the closing
/// tags' offset recorded in its checkpoint and continue from there.
#[derive(Debug)]
pub struct PvdSeries {
    path: PathBuf,
    file: File,
    /// Byte offset of the closing tags.
    tail: u64,
    /// Entries pushed.
    len: usize,
    /// Time of the last entry \[s\].
    last_time: Option<f64>,
}

impl PvdSeries {
    /// Starts an empty series at `path`, writing (and so replacing) an empty collection
    /// atomically.
    pub fn new(path: impl Into<PathBuf>) -> Result<Self> {
        let path = path.into();
        write_atomic(&path, format!("{PVD_HEADER}{PVD_FOOTER}").as_bytes())?;
        let file = OpenOptions::new()
            .write(true)
            .open(&path)
            .map_err(|e| IoError::os(&path, e))?;
        Ok(PvdSeries {
            path,
            file,
            tail: PVD_HEADER.len() as u64,
            len: 0,
            last_time: None,
        })
    }

    /// Continues the series at `path` that a checkpoint recorded with its closing tags at
    /// byte `tail`, `len` entries and the last entry's time `last_time` \[s\]: cuts the file
    /// back to `tail` (dropping the entries after the checkpoint) and writes the closing
    /// tags there. An error if the file is shorter or does not start as a collection.
    pub fn resume(
        path: impl Into<PathBuf>,
        tail: u64,
        len: usize,
        last_time: Option<f64>,
    ) -> Result<Self> {
        let path = path.into();
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .open(&path)
            .map_err(|e| IoError::os(&path, e))?;
        let size = file.metadata().map_err(|e| IoError::os(&path, e))?.len();
        let mut start = vec![0; PVD_HEADER.len()];
        let starts = std::io::Read::read_exact(&mut file, &mut start).is_ok()
            && start == PVD_HEADER.as_bytes();
        if size < tail || tail < PVD_HEADER.len() as u64 || !starts {
            return Err(IoError::format(
                &path,
                format!("{size} bytes, not the collection the checkpoint recorded (closing tags at byte {tail})"),
            ));
        }
        let mut series = PvdSeries {
            path,
            file,
            tail,
            len,
            last_time,
        };
        series
            .write_at_tail(PVD_FOOTER.as_bytes())
            .and_then(|()| series.file.set_len(tail + PVD_FOOTER.len() as u64))
            .map_err(|e| IoError::os(&series.path, e))?;
        Ok(series)
    }

    /// Byte offset of the closing tags, what a checkpoint records.
    pub fn tail(&self) -> u64 {
        self.tail
    }

    /// Time of the last entry \[s\].
    pub fn last_time(&self) -> Option<f64> {
        self.last_time
    }

    /// Appends data file `file` (relative to the `.pvd`'s directory) at `time` \[s\], in
    /// place before the closing tags; `time` must be finite and greater than the previous
    /// one.
    pub fn push(&mut self, time: f64, file: &str) -> Result<()> {
        if !time.is_finite() {
            return Err(IoError::invalid(
                &self.path,
                format!("time {time} is not finite"),
            ));
        }
        if let Some(last) = self.last_time {
            if time <= last {
                return Err(IoError::invalid(
                    &self.path,
                    format!("time {time} does not follow the previous time {last}"),
                ));
            }
        }
        let mut entry = String::from("    <DataSet timestep=\"");
        push_f64(&mut entry, time);
        entry.push_str("\" group=\"\" part=\"0\" file=\"");
        push_xml_escaped(&mut entry, file);
        entry.push_str("\"/>\n");
        let entry_len = entry.len() as u64;
        entry.push_str(PVD_FOOTER);
        if let Err(source) = self.write_at_tail(entry.as_bytes()) {
            // Best effort: put the previous closing tags back.
            let _ = self
                .write_at_tail(PVD_FOOTER.as_bytes())
                .and_then(|()| self.file.set_len(self.tail + PVD_FOOTER.len() as u64));
            return Err(IoError::os(&self.path, source));
        }
        self.tail += entry_len;
        self.len += 1;
        self.last_time = Some(time);
        Ok(())
    }

    /// Number of entries pushed.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether no entry was pushed.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Fsyncs the `.pvd`, so that every entry pushed so far is durable.
    pub fn sync(&mut self) -> Result<()> {
        self.file.sync_all().map_err(|e| IoError::os(&self.path, e))
    }

    /// The `.pvd` path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Writes `bytes` at the closing tags' offset.
    fn write_at_tail(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        self.file.seek(SeekFrom::Start(self.tail))?;
        self.file.write_all(bytes)
    }
}

/// Appends `text` escaped for use inside a double-quoted XML attribute.
fn push_xml_escaped(out: &mut String, text: &str) {
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::TempDir;
    use vtkio::model::Piece;

    /// Reads `path` back with vtkio's XML reader.
    fn import(path: &Path) -> DataSet {
        Vtk::import(path).unwrap().data
    }

    /// The array named `name` among `attrs`.
    fn array<'a>(attrs: &'a [Attribute], name: &str) -> &'a IOBuffer {
        attrs
            .iter()
            .find_map(|a| match a {
                Attribute::DataArray(d) if d.name == name => Some(&d.data),
                _ => None,
            })
            .unwrap_or_else(|| panic!("no array {name}"))
    }

    fn f64s(buf: &IOBuffer) -> Vec<f64> {
        buf.clone().cast_into::<f64>().unwrap()
    }

    #[test]
    fn vtp_round_trips_points_and_fields_bit_for_bit() {
        let dir = TempDir::new("vtp");
        let path = dir.path().join("particles.vtp");
        let points = [[0.1, 0.2, 0.3], [1.0 / 3.0, -2e-300, 5.0], [7.0, 8.0, 9.0]];
        let radius = [0.002, 0.0025, 1.0 / 7.0];
        let velocity = [[1.0, 2.0, 3.0], [-4.0, 5.5, 6.0], [0.0, 0.0, -1e-9]];
        let id = [0_i64, 1, -7];
        let fields = [
            NamedField::scalar("radius", &radius),
            NamedField::vector("velocity", &velocity),
            NamedField::int("id", &id),
        ];
        write_points_vtp(&path, &points, &fields).unwrap();

        let DataSet::PolyData { pieces, .. } = import(&path) else {
            panic!("not PolyData")
        };
        let Piece::Inline(piece) = &pieces[0] else {
            panic!("not inline")
        };
        assert_eq!(f64s(&piece.points), points.concat());
        assert_eq!(f64s(array(&piece.data.point, "radius")), radius);
        assert_eq!(
            f64s(array(&piece.data.point, "velocity")),
            velocity.concat()
        );
        let ids: Vec<i64> = array(&piece.data.point, "id").clone().cast_into().unwrap();
        assert_eq!(ids, id);
        let (conn, offsets) = piece.verts.clone().unwrap().into_xml();
        assert_eq!(conn, [0, 1, 2]);
        assert_eq!(offsets, [1, 2, 3]);
    }

    #[test]
    fn an_empty_frame_keeps_its_zero_point_count() {
        // a stream's frame at t = 0: ParaView refuses a piece without NumberOfPoints
        let dir = TempDir::new("vtp-empty");
        let path = dir.path().join("empty.vtp");
        let radius: [f64; 0] = [];
        write_points_vtp(&path, &[], &[NamedField::scalar("radius", &radius)]).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text.matches("NumberOfPoints=\"0\"").count(), 1, "{text}");
        let DataSet::PolyData { pieces, .. } = import(&path) else {
            panic!("not PolyData")
        };
        let Piece::Inline(piece) = &pieces[0] else {
            panic!("not inline")
        };
        assert!(f64s(&piece.points).is_empty());
    }

    #[test]
    fn vtu_round_trips_triangles_with_cell_data() {
        let dir = TempDir::new("vtu-tri");
        let path = dir.path().join("wall.vtu");
        let points = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let tris = [[0, 1, 2], [0, 2, 3]];
        let pressure = [1.5e5, -0.25];
        let cells = Cells::Triangle(&tris);
        write_unstructured_vtu(
            &path,
            &points,
            &cells,
            &[],
            &[NamedField::scalar("pressure", &pressure)],
        )
        .unwrap();

        let DataSet::UnstructuredGrid { pieces, .. } = import(&path) else {
            panic!("not UnstructuredGrid")
        };
        let Piece::Inline(piece) = &pieces[0] else {
            panic!("not inline")
        };
        assert_eq!(f64s(&piece.points), points.concat());
        assert_eq!(piece.cells.types, [CellType::Triangle, CellType::Triangle]);
        let (conn, offsets) = piece.cells.cell_verts.clone().into_xml();
        assert_eq!(conn, [0, 1, 2, 0, 2, 3]);
        assert_eq!(offsets, [3, 6]);
        assert_eq!(f64s(array(&piece.data.cell, "pressure")), pressure);
    }

    #[test]
    fn vtu_writes_quadratic_tetra_type_24() {
        let dir = TempDir::new("vtu-tet10");
        let path = dir.path().join("tet10.vtu");
        let points: Vec<[f64; 3]> = (0..10).map(|i| [i as f64, 0.5 * i as f64, 0.0]).collect();
        let tets = [[0, 1, 2, 3, 4, 5, 6, 7, 8, 9]];
        let cells = Cells::QuadraticTetra(&tets);
        assert_eq!(cells.vtk_type(), 24);
        let disp = vec![[0.0, 0.0, 1e-3]; 10];
        write_unstructured_vtu(
            &path,
            &points,
            &cells,
            &[NamedField::vector("displacement", &disp)],
            &[],
        )
        .unwrap();
        let DataSet::UnstructuredGrid { pieces, .. } = import(&path) else {
            panic!("not UnstructuredGrid")
        };
        let Piece::Inline(piece) = &pieces[0] else {
            panic!("not inline")
        };
        assert_eq!(piece.cells.types, [CellType::QuadraticTetra]);
        assert_eq!(
            f64s(array(&piece.data.point, "displacement")),
            disp.concat()
        );
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("header_type=\"UInt64\""), "{text}");
    }

    #[test]
    fn cell_type_ids_match_vtk() {
        assert_eq!(Cells::Triangle(&[]).vtk_type(), 5);
        assert_eq!(Cells::QuadraticTriangle(&[]).vtk_type(), 22);
        assert_eq!(Cells::Tetra(&[]).vtk_type(), 10);
        assert_eq!(Cells::QuadraticTetra(&[]).vtk_type(), 24);
    }

    #[test]
    fn empty_point_set_is_valid() {
        let dir = TempDir::new("vtp-empty");
        let path = dir.path().join("none.vtp");
        write_points_vtp(&path, &[], &[NamedField::scalar("radius", &[])]).unwrap();
        assert!(matches!(import(&path), DataSet::PolyData { .. }));
    }

    #[test]
    fn bad_inputs_are_rejected_and_nothing_is_written() {
        let dir = TempDir::new("vtk-bad");
        let path = dir.path().join("bad.vtu");
        let points = [[0.0; 3]; 3];
        let err =
            write_points_vtp(&path, &points, &[NamedField::scalar("radius", &[1.0])]).unwrap_err();
        assert!(
            err.to_string()
                .contains("`radius` has 1 entries, expected 3"),
            "{err}"
        );
        let err = write_unstructured_vtu(&path, &points, &Cells::Triangle(&[[0, 1, 3]]), &[], &[])
            .unwrap_err();
        assert!(err.to_string().contains("refers to point 3"), "{err}");
        let r = [1.0; 3];
        let twice = [NamedField::scalar("r", &r), NamedField::scalar("r", &r)];
        assert!(write_points_vtp(&path, &points, &twice).is_err());
        assert!(write_points_vtp(&path, &points, &[NamedField::scalar("a<b", &r)]).is_err());
        assert!(err.to_string().contains("bad.vtu"), "{err}");
        assert!(!path.exists());
    }

    #[test]
    fn pvd_lists_files_in_order_and_is_valid_after_each_push() {
        let dir = TempDir::new("pvd");
        let path = dir.path().join("particles.pvd");
        let mut series = PvdSeries::new(&path).unwrap();
        let header = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n";
        let footer = "  </Collection>\n</VTKFile>\n";
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            format!("{header}{footer}")
        );
        series.push(0.0, "particles_000000.vtp").unwrap();
        series.push(2.5e-6, "particles_000010.vtp").unwrap();
        series.push(0.125, "a&b\".vtp").unwrap();
        let expected = format!(
            "{header}    <DataSet timestep=\"0\" group=\"\" part=\"0\" file=\"particles_000000.vtp\"/>\n    <DataSet timestep=\"2.5e-6\" group=\"\" part=\"0\" file=\"particles_000010.vtp\"/>\n    <DataSet timestep=\"0.125\" group=\"\" part=\"0\" file=\"a&amp;b&quot;.vtp\"/>\n{footer}"
        );
        assert_eq!(std::fs::read_to_string(&path).unwrap(), expected);
        assert_eq!(series.len(), 3);

        let err = series.push(0.125, "again.vtp").unwrap_err();
        assert!(err.to_string().contains("does not follow"), "{err}");
        assert!(series.push(f64::NAN, "nan.vtp").is_err());
        assert_eq!(std::fs::read_to_string(series.path()).unwrap(), expected);
    }
}
