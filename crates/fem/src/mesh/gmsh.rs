//! Gmsh `.msh` reader: formats 2.2 and 4.1, ASCII and binary (little-endian); tetra4
//! (type 4) and tetra10 (type 11) cells; physical groups of any dimension become node sets.

use std::collections::{BTreeMap, HashMap};
use std::io::Read;
use std::path::Path;

use super::TetMesh;
use crate::element::ElementKind;
use crate::error::{FemError, Result};

/// Reads a Gmsh mesh from a stream (the whole stream is consumed).
pub fn read_msh(mut reader: impl Read) -> Result<TetMesh> {
    let mut bytes = Vec::new();
    reader.read_to_end(&mut bytes)?;
    Parser {
        data: &bytes,
        pos: 0,
        binary: false,
    }
    .parse()
}

/// Opens and reads a Gmsh mesh file.
pub fn read_msh_file(path: impl AsRef<Path>) -> Result<TetMesh> {
    read_msh(std::io::BufReader::new(std::fs::File::open(path)?))
}

fn err(msg: impl Into<String>) -> FemError {
    FemError::MeshFormat(msg.into())
}

/// (dimension, node count) of a Gmsh element type.
fn element_info(ty: i64) -> std::result::Result<(i32, usize), String> {
    Ok(match ty {
        15 => (0, 1),
        1 => (1, 2),
        8 => (1, 3),
        26 => (1, 4),
        2 => (2, 3),
        3 => (2, 4),
        9 => (2, 6),
        10 => (2, 9),
        16 => (2, 8),
        21 => (2, 10),
        4 => (3, 4),
        5 => (3, 8),
        6 => (3, 6),
        7 => (3, 5),
        11 => (3, 10),
        12 => (3, 27),
        13 => (3, 18),
        14 => (3, 14),
        17 => (3, 20),
        18 => (3, 15),
        19 => (3, 13),
        _ => return Err(format!("unsupported Gmsh element type {ty}")),
    })
}

struct Parser<'a> {
    data: &'a [u8],
    pos: usize,
    binary: bool,
}

/// Everything collected from the file before building the mesh.
#[derive(Default)]
struct Raw {
    nodes: HashMap<u64, [f64; 3]>,
    node_order: Vec<u64>,
    tets: Vec<(ElementKind, Vec<u64>)>,
    /// Per tetrahedron: its Gmsh tag and the byte offset of its record.
    origins: Vec<(i64, usize)>,
    names: HashMap<(i32, i32), String>,
    entity_physicals: HashMap<(i32, i32), Vec<i32>>,
    group_nodes: BTreeMap<(i32, i32), Vec<u64>>,
}

impl<'a> Parser<'a> {
    /// `line N` of byte offset `at` (ASCII) or `byte N` (binary).
    fn place(&self, at: usize) -> String {
        if self.binary {
            format!("byte {at}")
        } else {
            let at = at.min(self.data.len());
            format!(
                "line {}",
                self.data[..at].iter().filter(|&&b| b == b'\n').count() + 1
            )
        }
    }

    /// A format error at the current position.
    fn fail(&self, msg: impl std::fmt::Display) -> FemError {
        err(format!("{}: {msg}", self.place(self.pos)))
    }

    /// Skips whitespace (ASCII files), so that `pos` is where the next record starts.
    fn skip_space(&mut self) {
        while !self.binary
            && self.pos < self.data.len()
            && self.data[self.pos].is_ascii_whitespace()
        {
            self.pos += 1;
        }
    }

    fn line(&mut self) -> Option<&'a str> {
        if self.pos >= self.data.len() {
            return None;
        }
        let rest = &self.data[self.pos..];
        let end = rest.iter().position(|&b| b == b'\n').unwrap_or(rest.len());
        self.pos += (end + 1).min(rest.len());
        Some(std::str::from_utf8(&rest[..end]).unwrap_or("").trim())
    }

    fn token(&mut self) -> Result<&'a str> {
        while self.pos < self.data.len() && self.data[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        let start = self.pos;
        while self.pos < self.data.len() && !self.data[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        if start == self.pos {
            return Err(self.fail("the file ends in the middle of a section (cut short?)"));
        }
        std::str::from_utf8(&self.data[start..self.pos]).map_err(|_| self.fail("invalid UTF-8"))
    }

    fn bytes<const N: usize>(&mut self) -> Result<[u8; N]> {
        let b = self.data.get(self.pos..self.pos + N).ok_or_else(|| {
            self.fail("the binary data ends in the middle of a section (cut short?)")
        })?;
        self.pos += N;
        Ok(b.try_into().expect("length N"))
    }

    /// An integer: ASCII token, or a binary value of `width` bytes (4 = int, 8 = size_t).
    fn int(&mut self, width: usize) -> Result<i64> {
        if !self.binary {
            let t = self.token()?;
            return t
                .parse()
                .map_err(|_| self.fail(format!("expected an integer, found `{t}`")));
        }
        Ok(if width == 4 {
            i64::from(i32::from_le_bytes(self.bytes()?))
        } else {
            u64::from_le_bytes(self.bytes()?) as i64
        })
    }

    fn float(&mut self) -> Result<f64> {
        if self.binary {
            Ok(f64::from_le_bytes(self.bytes()?))
        } else {
            let t = self.token()?;
            t.parse()
                .map_err(|_| self.fail(format!("expected a number, found `{t}`")))
        }
    }

    /// The coordinates of node `tag` \[m\], which must be finite.
    fn point(&mut self, tag: u64) -> Result<[f64; 3]> {
        let x = [self.float()?, self.float()?, self.float()?];
        match x.iter().find(|c| !c.is_finite()) {
            Some(c) => Err(self.fail(format!(
                "node {tag} has a coordinate {c}, not a finite number"
            ))),
            None => Ok(x),
        }
    }

    fn count(&mut self, width: usize) -> Result<usize> {
        let n = self.int(width)?;
        usize::try_from(n).map_err(|_| self.fail(format!("negative count {n}")))
    }

    fn skip_to_end(&mut self, section: &str) -> Result<()> {
        let end = format!("$End{section}");
        while let Some(l) = self.line() {
            if l == end {
                return Ok(());
            }
        }
        Err(self.fail(format!("the file ends before {end} (cut short?)")))
    }

    fn parse(mut self) -> Result<TetMesh> {
        let mut version = None;
        let mut raw = Raw::default();
        while let Some(l) = self.line() {
            let Some(section) = l.strip_prefix('$') else {
                continue;
            };
            match section {
                "MeshFormat" => {
                    let header = self
                        .line()
                        .ok_or_else(|| self.fail("missing format line"))?;
                    let mut it = header.split_whitespace();
                    let v = it.next().unwrap_or("");
                    self.binary = it.next() == Some("1");
                    version = Some(match v {
                        "2.2" => 2,
                        "4.1" => 4,
                        _ => {
                            return Err(
                                self.fail(format!("unsupported msh version {v} (need 2.2 or 4.1)"))
                            )
                        }
                    });
                    if self.binary && i32::from_le_bytes(self.bytes()?) != 1 {
                        return Err(self.fail("big-endian binary msh is not supported"));
                    }
                }
                "PhysicalNames" => {
                    let n: usize = self
                        .line()
                        .and_then(|s| s.parse().ok())
                        .ok_or_else(|| self.fail("bad $PhysicalNames"))?;
                    for _ in 0..n {
                        let l = self
                            .line()
                            .ok_or_else(|| self.fail("truncated $PhysicalNames"))?;
                        let mut it = l.splitn(3, char::is_whitespace);
                        let dim = it.next().and_then(|s| s.parse().ok());
                        let tag = it.next().and_then(|s| s.parse().ok());
                        let name = it.next().map(|s| s.trim().trim_matches('"').to_owned());
                        match (dim, tag, name) {
                            (Some(d), Some(t), Some(nm)) => raw.names.insert((d, t), nm),
                            _ => return Err(self.fail(format!("bad physical name line `{l}`"))),
                        };
                    }
                }
                "Entities" if version == Some(4) => self.entities(&mut raw)?,
                "Nodes" => match version {
                    Some(2) => self.nodes_v2(&mut raw)?,
                    Some(4) => self.nodes_v4(&mut raw)?,
                    _ => return Err(self.fail("$Nodes before $MeshFormat")),
                },
                "Elements" => match version {
                    Some(2) => self.elements_v2(&mut raw)?,
                    Some(4) => self.elements_v4(&mut raw)?,
                    _ => return Err(self.fail("$Elements before $MeshFormat")),
                },
                s if s.starts_with("End") => continue,
                _ => {}
            }
            self.skip_to_end(section)?;
        }
        if version.is_none() {
            return Err(err("no $MeshFormat section: not a Gmsh .msh file"));
        }
        build(raw, &|at| self.place(at))
    }

    fn entities(&mut self, raw: &mut Raw) -> Result<()> {
        let counts = [
            self.count(8)?,
            self.count(8)?,
            self.count(8)?,
            self.count(8)?,
        ];
        for (dim, &n) in counts.iter().enumerate() {
            for _ in 0..n {
                let tag = self.int(4)? as i32;
                for _ in 0..if dim == 0 { 3 } else { 6 } {
                    self.float()?;
                }
                let np = self.count(8)?;
                let phys = (0..np)
                    .map(|_| self.int(4).map(|t| t as i32))
                    .collect::<Result<Vec<_>>>()?;
                if dim > 0 {
                    let nb = self.count(8)?;
                    for _ in 0..nb {
                        self.int(4)?;
                    }
                }
                raw.entity_physicals.insert((dim as i32, tag), phys);
            }
        }
        Ok(())
    }

    fn nodes_v2(&mut self, raw: &mut Raw) -> Result<()> {
        let n: usize = self
            .token()?
            .parse()
            .map_err(|_| self.fail("bad node count"))?;
        if self.binary {
            self.line();
        }
        for _ in 0..n {
            let tag = self.int(4)? as u64;
            let x = self.point(tag)?;
            raw.nodes.insert(tag, x);
            raw.node_order.push(tag);
        }
        Ok(())
    }

    fn nodes_v4(&mut self, raw: &mut Raw) -> Result<()> {
        let blocks = self.count(8)?;
        let _total = self.count(8)?;
        self.count(8)?;
        self.count(8)?;
        for _ in 0..blocks {
            let dim = self.int(4)?;
            let _entity = self.int(4)?;
            let parametric = self.int(4)? != 0;
            let n = self.count(8)?;
            let tags = (0..n)
                .map(|_| self.int(8).map(|t| t as u64))
                .collect::<Result<Vec<_>>>()?;
            let extra = if parametric { dim as usize } else { 0 };
            for tag in tags {
                let x = self.point(tag)?;
                for _ in 0..extra {
                    self.float()?;
                }
                raw.nodes.insert(tag, x);
                raw.node_order.push(tag);
            }
        }
        Ok(())
    }

    fn elements_v2(&mut self, raw: &mut Raw) -> Result<()> {
        let n: usize = self
            .token()?
            .parse()
            .map_err(|_| self.fail("bad element count"))?;
        if self.binary {
            self.line();
        }
        let mut read = 0;
        while read < n {
            self.skip_space();
            let start = self.pos;
            let (id, ty, count, ntags) = if self.binary {
                (0, self.int(4)?, self.count(4)?, Some(self.count(4)?))
            } else {
                (self.int(4)?, self.int(4)?, 1, None)
            };
            let ntags = match ntags {
                Some(t) => t,
                None => self.count(4)?,
            };
            let (dim, nn) = element_info(ty).map_err(|e| self.fail(e))?;
            for _ in 0..count {
                let record = if self.binary { self.pos } else { start };
                let id = if self.binary { self.int(4)? } else { id };
                let tags = (0..ntags)
                    .map(|_| self.int(4))
                    .collect::<Result<Vec<_>>>()?;
                let nodes = (0..nn)
                    .map(|_| self.int(4).map(|t| t as u64))
                    .collect::<Result<Vec<_>>>()?;
                let phys = tags.first().copied().unwrap_or(0) as i32;
                if phys > 0 {
                    raw.group_nodes
                        .entry((dim, phys))
                        .or_default()
                        .extend_from_slice(&nodes);
                }
                push_tet(raw, ty, nodes, (id, record));
            }
            read += count;
        }
        Ok(())
    }

    fn elements_v4(&mut self, raw: &mut Raw) -> Result<()> {
        let blocks = self.count(8)?;
        for _ in 0..3 {
            self.count(8)?;
        }
        for _ in 0..blocks {
            let dim = self.int(4)? as i32;
            let entity = self.int(4)? as i32;
            let ty = self.int(4)?;
            let n = self.count(8)?;
            let (_, nn) = element_info(ty).map_err(|e| self.fail(e))?;
            let phys = raw
                .entity_physicals
                .get(&(dim, entity))
                .cloned()
                .unwrap_or_default();
            for _ in 0..n {
                self.skip_space();
                let record = self.pos;
                let id = self.int(8)?;
                let nodes = (0..nn)
                    .map(|_| self.int(8).map(|t| t as u64))
                    .collect::<Result<Vec<_>>>()?;
                for &p in &phys {
                    raw.group_nodes
                        .entry((dim, p))
                        .or_default()
                        .extend_from_slice(&nodes);
                }
                push_tet(raw, ty, nodes, (id, record));
            }
        }
        Ok(())
    }
}

/// Keeps a tetra4 or tetra10 element (others are skipped) with its (tag, record offset).
fn push_tet(raw: &mut Raw, ty: i64, mut nodes: Vec<u64>, origin: (i64, usize)) {
    let kind = match ty {
        4 => ElementKind::Tet4,
        11 => {
            // Gmsh tetra10 lists edges 01, 12, 20, 03, 23, 13; VTK wants ..., 13, 23.
            nodes.swap(8, 9);
            ElementKind::Tet10
        }
        _ => return,
    };
    raw.tets.push((kind, nodes));
    raw.origins.push(origin);
}

/// The mesh of the collected tetrahedra; `place` gives the line (or byte) of a record's
/// offset, for errors naming an element by its Gmsh tag.
fn build(raw: Raw, place: &dyn Fn(usize) -> String) -> Result<TetMesh> {
    let kind = raw
        .tets
        .first()
        .map(|t| t.0)
        .ok_or_else(|| err("no tetra4 or tetra10 elements"))?;
    let element_error = |e: usize, reason: String| FemError::MshElement {
        tag: raw.origins[e].0,
        place: place(raw.origins[e].1),
        reason,
    };
    if let Some(e) = raw.tets.iter().position(|t| t.0 != kind) {
        return Err(element_error(
            e,
            format!(
                "a {:?} among {kind:?} elements: one element type per mesh",
                raw.tets[e].0
            ),
        ));
    }
    for (e, (_, nodes)) in raw.tets.iter().enumerate() {
        if let Some(k) = (1..nodes.len()).find(|&k| nodes[..k].contains(&nodes[k])) {
            return Err(element_error(e, format!("node {} appears twice", nodes[k])));
        }
        if let Some(n) = nodes.iter().find(|n| !raw.nodes.contains_key(n)) {
            return Err(element_error(
                e,
                format!("node {n} is not defined in $Nodes"),
            ));
        }
    }
    // keep only nodes used by tetrahedra, numbered in file order
    let mut used: HashMap<u64, usize> = raw
        .tets
        .iter()
        .flat_map(|t| t.1.iter().map(|&n| (n, usize::MAX)))
        .collect();
    let mut points = Vec::with_capacity(used.len());
    for tag in &raw.node_order {
        if let Some(idx) = used.get_mut(tag) {
            if *idx == usize::MAX {
                *idx = points.len();
                points.push(raw.nodes[tag]);
            }
        }
    }
    // Every node of a tetrahedron is defined (checked above), so found in file order.
    let conn: Vec<usize> = raw
        .tets
        .iter()
        .flat_map(|t| t.1.iter())
        .map(|n| used[n])
        .collect();
    let mut mesh = TetMesh::try_new(kind, points, conn).map_err(|e| match e {
        FemError::InvertedElement { element, jacobian } => element_error(
            element,
            format!(
                "inverted or degenerate (Jacobian determinant {jacobian:e} m^3): its nodes are \
                 numbered inside out, or lie in one plane"
            ),
        ),
        e => e,
    })?;
    for ((dim, tag), nodes) in raw.group_nodes {
        let name = raw
            .names
            .get(&(dim, tag))
            .cloned()
            .unwrap_or_else(|| format!("physical_{dim}_{tag}"));
        let ids: Vec<usize> = nodes
            .iter()
            .filter_map(|t| used.get(t).copied())
            .filter(|&i| i != usize::MAX)
            .collect();
        let mut all = mesh.node_sets().get(&name).cloned().unwrap_or_default();
        all.extend(ids);
        mesh.insert_node_set(name, all)?;
    }
    Ok(mesh)
}
