//! Ground-truth obstacle geometry of a scene: boxes (axis-aligned or
//! oriented) and triangle meshes, as parry3d shapes in the world frame.

use parry3d_f64::bounding_volume::Aabb as ParryAabb;
use parry3d_f64::math::{Mat3, Pose, Rotation};
use parry3d_f64::shape::{Cuboid, Shape, TriMesh, TriMeshFlags};

use crate::geometry::{Aabb, Vec3};

#[derive(Debug, thiserror::Error)]
pub enum ObstacleError {
    #[error("mesh obstacle {index}: {reason}")]
    BadMesh { index: usize, reason: String },
    #[error("box obstacle {index}: half extents must be positive and finite, got {half:?}")]
    BadBox { index: usize, half: [f64; 3] },
}

pub struct Obstacle {
    pub pose: Pose,
    pub shape: Box<dyn Shape>,
    /// Closed meshes and boxes have an inside; an open mesh is only a surface.
    pub solid: bool,
    pub aabb: Aabb,
}

/// All obstacles of a scene. Queries skip obstacles by their bounding boxes.
#[derive(Default)]
pub struct ObstacleSet {
    pub obstacles: Vec<Obstacle>,
}

fn to_aabb(a: ParryAabb) -> Aabb {
    Aabb::new(a.mins, a.maxs)
}

impl ObstacleSet {
    pub fn new() -> Self {
        Self::default()
    }

    /// A box of the given half extents, rotated by the row-major matrix
    /// `rotation` about its centre.
    pub fn add_box(
        &mut self,
        center: Vec3,
        half_extents: Vec3,
        rotation: [[f64; 3]; 3],
    ) -> Result<(), ObstacleError> {
        let h = half_extents;
        if !(h.is_finite() && h.min_element() > 0.0) {
            return Err(ObstacleError::BadBox {
                index: self.obstacles.len(),
                half: h.to_array(),
            });
        }
        let r = rotation;
        let m = Mat3::from_cols(
            Vec3::new(r[0][0], r[1][0], r[2][0]),
            Vec3::new(r[0][1], r[1][1], r[2][1]),
            Vec3::new(r[0][2], r[1][2], r[2][2]),
        );
        let pose = Pose::from_parts(center, Rotation::from_mat3(&m).normalize());
        let shape = Cuboid::new(h);
        let aabb = to_aabb(shape.compute_aabb(&pose));
        self.obstacles.push(Obstacle {
            pose,
            shape: Box::new(shape),
            solid: true,
            aabb,
        });
        Ok(())
    }

    /// A triangle mesh given in world coordinates. `solid` says the mesh is
    /// closed and consistently oriented, so points inside it are in collision.
    pub fn add_mesh(
        &mut self,
        vertices: Vec<Vec3>,
        triangles: Vec<[u32; 3]>,
        solid: bool,
    ) -> Result<(), ObstacleError> {
        let index = self.obstacles.len();
        let bad = |reason: String| ObstacleError::BadMesh { index, reason };
        if let Some(t) = triangles
            .iter()
            .find(|t| t.iter().any(|&i| i as usize >= vertices.len()))
        {
            return Err(bad(format!("triangle {t:?} refers to a missing vertex")));
        }
        if vertices.iter().any(|v| !v.is_finite()) {
            return Err(bad("vertices must be finite".into()));
        }
        let flags = if solid {
            TriMeshFlags::ORIENTED | TriMeshFlags::MERGE_DUPLICATE_VERTICES
        } else {
            TriMeshFlags::empty()
        };
        let mesh =
            TriMesh::with_flags(vertices, triangles, flags).map_err(|e| bad(format!("{e:?}")))?;
        let pose = Pose::IDENTITY;
        let aabb = to_aabb(mesh.compute_aabb(&pose));
        self.obstacles.push(Obstacle {
            pose,
            shape: Box::new(mesh),
            solid,
            aabb,
        });
        Ok(())
    }

    pub fn len(&self) -> usize {
        self.obstacles.len()
    }

    pub fn is_empty(&self) -> bool {
        self.obstacles.is_empty()
    }
}

impl Obstacle {
    /// Distance from `p` to the obstacle; 0 inside a solid obstacle.
    pub fn distance_to_point(&self, p: Vec3) -> f64 {
        // parry's mesh projection reports the distance to the surface even
        // for points inside, so containment is tested first.
        if self.solid && self.shape.contains_point(&self.pose, p) {
            0.0
        } else {
            self.shape.distance_to_point(&self.pose, p, self.solid)
        }
    }
}
