//! Walls: planes, cylinders and STL mesh walls with their motion.
use super::{v3, Builder, MaterialNames};
use crate::error::SceneError;
use crate::schema;
use tephra_dem::prelude::*;
use tephra_dem::walls::{Wall, WallShape};

/// Vertices \[m\] and triangles of a surface read from an STL file.
pub(super) type Surface = (Vec<Vector3<f64>>, Vec<[u32; 3]>);

impl Builder<'_> {
    /// The `walls:` entries, and the material of each (in order).
    pub(super) fn walls(
        &self,
        entries: &[schema::WallDto],
        names: &mut MaterialNames,
    ) -> Result<(WallSet, Vec<MaterialId>), SceneError> {
        let mut walls = WallSet::default();
        let mut wall_materials = Vec::new();
        for (k, w) in entries.iter().enumerate() {
            let field = |f: &str| format!("walls[{k}].{f}");
            let material = names.id(self, "walls", &w.material, field("material"))?;
            wall_materials.push(material);
            let wall_material = WallMaterial {
                material,
                rigid: w.rigid,
            };
            if walls.walls.iter().any(|o| o.name == w.name)
                || walls.meshes.iter().any(|o| o.name == w.name)
            {
                return Err(self.error(
                    "walls",
                    1,
                    &w.name,
                    field("name"),
                    format!("wall name `{}` is used twice", w.name),
                ));
            }
            if w.mesh.is_none() && (w.motion.is_some() || w.surface_velocity.is_some()) {
                return Err(self.error(
                    "walls",
                    0,
                    &w.name,
                    field(if w.motion.is_some() {
                        "motion"
                    } else {
                        "surface_velocity"
                    }),
                    "`motion` and `surface_velocity` apply to a `mesh` wall only".into(),
                ));
            }
            let shape = match (&w.plane, &w.cylinder, &w.mesh) {
                (None, None, Some(m)) => {
                    walls
                        .meshes
                        .push(self.mesh_wall(w, m, wall_material, &field)?);
                    continue;
                }
                (Some(p), None, None) => {
                    let plane = PlaneWall {
                        point: v3(&p.point),
                        normal: self.unit(&p.normal, &w.name, field("plane.normal"))?,
                        velocity: w.velocity.as_ref().map_or(Vector3::zeros(), v3),
                    };
                    if let Some(v_n) = plane.normal_velocity() {
                        return Err(self.error(
                            "walls",
                            0,
                            &w.name,
                            field("velocity"),
                            format!(
                                "a plane cannot move: its velocity has the normal part {v_n} m/s; \
                                 give a surface velocity in the plane"
                            ),
                        ));
                    }
                    WallShape::Plane(plane)
                }
                (None, Some(c), None) => {
                    if w.velocity.is_some() {
                        return Err(self.error(
                            "walls",
                            0,
                            &w.name,
                            field("velocity"),
                            "a cylinder takes `angular_velocity`, not `velocity`".into(),
                        ));
                    }
                    WallShape::Cylinder(CylinderWall {
                        axis_point: v3(&c.axis_point),
                        axis: self.unit(&c.axis, &w.name, field("cylinder.axis"))?,
                        radius: c.radius.0,
                        angular_velocity: c.angular_velocity.map_or(0.0, |a| a.0),
                    })
                }
                _ => {
                    return Err(self.error(
                        "walls",
                        0,
                        &w.name,
                        format!("walls[{k}]"),
                        "give exactly one of `plane`, `cylinder` and `mesh`".into(),
                    ))
                }
            };
            walls.push(Wall::new(w.name.clone(), shape, wall_material));
        }
        Ok((walls, wall_materials))
    }

    /// The vertices (scaled, then translated) and triangles of the STL `file` (relative to
    /// the scene file); an error in `section` names the file.
    pub(super) fn read_mesh(
        &self,
        section: &str,
        file: &str,
        scale: Option<schema::Positive>,
        translate: Option<&schema::Vec3>,
        field: String,
    ) -> Result<Surface, SceneError> {
        let path = crate::paths::resolve(self.file, file)
            .map_err(|reason| self.error(section, 0, file, field.clone(), reason))?;
        let mesh = tephra_io::stl::read_stl(&path).map_err(|e| {
            self.error(
                section,
                0,
                file,
                field,
                format!("cannot read the mesh `{file}`: {e}"),
            )
        })?;
        let (scale, offset) = (
            scale.map_or(1.0, |s| s.0),
            translate.map_or(Vector3::zeros(), v3),
        );
        let vertices = mesh
            .vertices
            .iter()
            .map(|x| Vector3::from(*x) * scale + offset)
            .collect();
        Ok((vertices, mesh.triangles))
    }

    /// The mesh wall of entry `w` (`m` its `mesh:`).
    fn mesh_wall(
        &self,
        w: &schema::WallDto,
        m: &schema::MeshFileDto,
        material: WallMaterial,
        field: &dyn Fn(&str) -> String,
    ) -> Result<MeshWall, SceneError> {
        if w.velocity.is_some() {
            return Err(self.error(
                "walls",
                0,
                &w.name,
                field("velocity"),
                "a mesh takes `motion` or `surface_velocity`, not `velocity`".into(),
            ));
        }
        let (vertices, triangles) = self.read_mesh(
            "walls",
            &m.file,
            m.scale,
            m.translate.as_ref(),
            field("mesh.file"),
        )?;
        let mut mesh = TriangleMesh::try_new(vertices, triangles).map_err(|e| {
            self.error(
                "walls",
                0,
                &m.file,
                field("mesh.file"),
                format!("the mesh `{}` is unusable: {e}", m.file),
            )
        })?;
        if let Some(v) = &w.surface_velocity {
            mesh.set_surface_velocity(v3(v));
        }
        let motion = match &w.motion {
            None => MeshMotion::Static,
            Some(schema::MotionDto {
                rotation: Some(r),
                translation: None,
            }) => MeshMotion::Rotation {
                point: v3(&r.point),
                axis: self.unit(&r.axis, &w.name, field("motion.rotation.axis"))?,
                angular_velocity: r.angular_velocity.0,
            },
            Some(schema::MotionDto {
                rotation: None,
                translation: Some(t),
            }) => MeshMotion::Translation {
                velocity: v3(&t.velocity),
            },
            Some(_) => {
                return Err(self.error(
                    "walls",
                    0,
                    &w.name,
                    field("motion"),
                    "give exactly one of `rotation` and `translation`".into(),
                ))
            }
        };
        Ok(MeshWall::new(w.name.clone(), mesh, material, motion))
    }

    /// `v` normalised, or an error for a zero vector.
    fn unit(
        &self,
        v: &schema::Vec3,
        wall: &str,
        field: String,
    ) -> Result<Vector3<f64>, SceneError> {
        let v = v3(v);
        let n = v.norm();
        if n == 0.0 {
            return Err(self.error(
                "walls",
                0,
                wall,
                field,
                "must not be the zero vector".into(),
            ));
        }
        Ok(v / n)
    }
}
