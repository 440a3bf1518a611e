//! The contacts of a sphere with a mesh, one per touched surface feature (rules in the
//! [module docs](super)).
use super::{closest_point_on_triangle, Feature, TriangleMesh, SAME_POINT};
use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// One contact of a sphere with a mesh surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshContact {
    /// Radius minus distance from the centre to `point` [m]; positive when touching.
    pub overlap: f64,
    /// Unit normal from the surface toward the sphere centre.
    pub normal: V3,
    /// Closest point on the surface [m].
    pub point: V3,
    /// Triangle the contact is reported on.
    pub triangle: u32,
    /// Barycentric coordinates of `point` in `triangle` (weights of its vertices a, b, c).
    pub barycentric: [f64; 3],
    /// Feature of `triangle` the point lies on; [`TriangleMesh::owners`] lists its triangles.
    pub feature: Feature,
}

impl MeshContact {
    /// Whether this contact replaces `other` when both are one (rule 3 and 4 of the module
    /// docs): the lower-dimensional feature, then the deeper.
    fn supersedes(&self, other: &MeshContact) -> bool {
        let (d, e) = (self.feature.dimension(), other.feature.dimension());
        d < e || (d == e && self.overlap > other.overlap)
    }
}

impl TriangleMesh {
    /// Triangles sharing the feature of `contact`: its triangle for a face, the edge's
    /// triangles for an edge, the vertex's triangles for a vertex (ascending).
    pub fn owners<'a>(&'a self, contact: &'a MeshContact) -> &'a [u32] {
        self.feature_owners(contact.triangle as usize, contact.feature)
            .unwrap_or(std::slice::from_ref(&contact.triangle))
    }

    /// Owners of an edge or vertex feature of triangle `t`; `None` for a face.
    fn feature_owners(&self, t: usize, feature: Feature) -> Option<&[u32]> {
        match feature {
            Feature::Face => None,
            Feature::Edge(k) => Some(
                self.edge_owners
                    .row(self.triangle_edges[t][k as usize] as usize),
            ),
            Feature::Vertex(k) => Some(
                self.vertex_owners
                    .row(self.triangles[t][k as usize] as usize),
            ),
        }
    }
    /// Whether a sphere (`center` [m], `radius` [m]) penetrates the surface: some triangle
    /// lies closer than `radius` to the centre. `scratch` holds the candidate triangles.
    pub fn overlaps_sphere(&self, center: &V3, radius: f64, scratch: &mut Vec<u32>) -> bool {
        self.candidates(center, radius, scratch);
        scratch.iter().any(|&k| {
            let [a, b, c] = self.triangles[k as usize].map(|i| self.vertices[i as usize]);
            let (q, _, _) = closest_point_on_triangle(center, &a, &b, &c);
            (q - center).norm() < radius
        })
    }

    /// Writes into `out` the contacts of a sphere (`center` [m], `radius` [m]) with the surface
    /// whose overlap exceeds `−reach` [m], one per touched feature (module docs). `scratch`
    /// holds the candidate triangles (ascending; the index's candidates less those whose
    /// bounding disc and plane keep them beyond `radius + reach`); neither allocates once grown.
    pub fn sphere_contacts(
        &self,
        center: &V3,
        radius: f64,
        reach: f64,
        scratch: &mut Vec<u32>,
        out: &mut Vec<MeshContact>,
    ) {
        self.near_candidates(center, radius + reach, scratch);
        self.contacts_among(center, radius, reach, scratch, out);
    }

    /// [`TriangleMesh::sphere_contacts`] over the given candidate triangles.
    pub(super) fn contacts_among(
        &self,
        center: &V3,
        radius: f64,
        reach: f64,
        candidates: &[u32],
        out: &mut Vec<MeshContact>,
    ) {
        out.clear();
        let tol = SAME_POINT * radius;
        for &t in candidates {
            let (point, barycentric, feature) = self.closest_point(center, t as usize);
            let offset = center - point;
            let distance = offset.norm();
            if radius - distance <= -reach
                || !self.is_local_minimum(center, t, feature, &point, tol)
            {
                continue;
            }
            let n = self.normals[t as usize];
            let normal = if feature == Feature::Face || distance <= tol {
                if offset.dot(&n) < 0.0 {
                    -n
                } else {
                    n
                }
            } else {
                offset / distance
            };
            let contact = MeshContact {
                overlap: radius - distance,
                normal,
                point,
                triangle: t,
                barycentric,
                feature,
            };
            let same_point = |c: &MeshContact| (c.point - point).norm() <= tol;
            let coplanar = |c: &MeshContact| c.normal.dot(&normal) >= self.coplanar_cos;
            match out.iter_mut().find(|c| same_point(c) || coplanar(c)) {
                // rule 3 at one point, rule 4 (the deeper) between nearly coplanar patches
                Some(c) if same_point(c) && contact.supersedes(c) => *c = contact,
                Some(c) if !same_point(c) && contact.overlap > c.overlap => *c = contact,
                Some(_) => {}
                None => out.push(contact),
            }
        }
    }

    fn closest_point(&self, p: &V3, t: usize) -> (V3, [f64; 3], Feature) {
        let [a, b, c] = self.triangles[t].map(|i| &self.vertices[i as usize]);
        closest_point_on_triangle(p, a, b, c)
    }

    /// Rule 2 of the module docs: a face point always counts; an edge or vertex point only if
    /// every triangle sharing the feature has its closest point there too.
    /// `tol` [m] is the same-point tolerance.
    fn is_local_minimum(
        &self,
        center: &V3,
        t: u32,
        feature: Feature,
        point: &V3,
        tol: f64,
    ) -> bool {
        self.feature_owners(t as usize, feature)
            .is_none_or(|owners| {
                owners.iter().all(|&o| {
                    o == t || (self.closest_point(center, o as usize).0 - point).norm() <= tol
                })
            })
    }
}
