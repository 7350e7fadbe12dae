//! Ground-truth obstacle geometry of a scene: boxes (axis-aligned or
//! oriented) and triangle meshes, as parry3d shapes in the world frame.

use parry3d_f64::bounding_volume::Aabb as ParryAabb;
use parry3d_f64::math::{Mat3, Pose, Rotation};
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy};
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
    /// The obstacle is exactly its `aabb` (an axis-aligned box): distances
    /// to points are computed in closed form, and rasterisers may take the
    /// fast path (`boxes`).
    pub is_aabb: bool,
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

    /// A bounding volume hierarchy over the obstacles' boxes (parry's `Bvh`,
    /// binned build), leaf `i` standing for obstacle `i`: what the laser's
    /// rays and the exact checker's segments walk, so a query touches only
    /// the obstacles near it (maps from OctoMap files have 10^4-10^5 boxes).
    pub fn hierarchy(&self) -> Bvh {
        let leaves: Vec<ParryAabb> = self.obstacles.iter().map(|o| ParryAabb::new(o.aabb.min, o.aabb.max)).collect();
        if leaves.is_empty() {
            Bvh::new()
        } else {
            Bvh::from_leaves(BvhBuildStrategy::Binned, &leaves)
        }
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
        let identity = r == [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let pose = if identity {
            Pose::from_translation(center)
        } else {
            Pose::from_parts(center, Rotation::from_mat3(&m).normalize())
        };
        let shape = Cuboid::new(h);
        let aabb = if identity {
            Aabb::new(center - h, center + h)
        } else {
            to_aabb(shape.compute_aabb(&pose))
        };
        self.obstacles.push(Obstacle {
            pose,
            shape: Box::new(shape),
            solid: true,
            aabb,
            is_aabb: identity,
        });
        Ok(())
    }

    /// An axis-aligned box from its corners (e.g. a leaf of an occupancy
    /// map); `min < max` on every axis.
    pub fn add_aabb(&mut self, min: Vec3, max: Vec3) -> Result<(), ObstacleError> {
        let (c, h) = ((min + max) * 0.5, (max - min) * 0.5);
        if !(min.is_finite() && max.is_finite() && h.min_element() > 0.0) {
            return Err(ObstacleError::BadBox { index: self.obstacles.len(), half: h.to_array() });
        }
        self.obstacles.push(Obstacle {
            pose: Pose::from_translation(c),
            shape: Box::new(Cuboid::new(h)),
            solid: true,
            aabb: Aabb::new(min, max),
            is_aabb: true,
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
            is_aabb: false,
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
        if self.is_aabb {
            return aabb_point_distance(&self.aabb, p);
        }
        // parry's mesh projection reports the distance to the surface even
        // for points inside, so containment is tested first.
        if self.solid && self.shape.contains_point(&self.pose, p) {
            0.0
        } else {
            self.shape.distance_to_point(&self.pose, p, self.solid)
        }
    }
}

impl Obstacle {
    /// Distance from the box `b` to the obstacle: 0 where they meet, or
    /// where a solid obstacle holds `b`'s centre (parry measures a mesh's
    /// distance to its surface).
    pub fn distance_to_aabb(&self, b: &Aabb) -> f64 {
        if self.is_aabb {
            return aabb_distance(&self.aabb, b);
        }
        let (centre, half) = ((b.min + b.max) * 0.5, b.extent() * 0.5);
        if self.solid && self.shape.contains_point(&self.pose, centre) {
            return 0.0;
        }
        let cube = Cuboid::new(half);
        let cube_pose = Pose::from_translation(centre);
        // parry's cuboid-cuboid distance picks features and overstates it
        // by millimetres; GJK on the support maps converges to it.
        if let Some(convex) = self.shape.as_support_map() {
            let pose12 = self.pose.inv_mul(&cube_pose);
            return parry3d_f64::query::details::distance_support_map_support_map(&pose12, convex, &cube);
        }
        match parry3d_f64::query::distance(&self.pose, &*self.shape, &cube_pose, &cube) {
            Ok(d) => d.distance,
            // A pair parry cannot measure: the centre's distance less the
            // half diagonal, which never overstates it.
            Err(_) => (self.distance_to_point(centre) - half.length()).max(0.0),
        }
    }
}

/// Distance from `p` to the box `b` (0 inside).
#[inline]
pub fn aabb_point_distance(b: &Aabb, p: Vec3) -> f64 {
    (b.min - p).max(p - b.max).max(Vec3::ZERO).length()
}

/// Distance between two boxes (0 where they meet).
#[inline]
pub fn aabb_distance(a: &Aabb, b: &Aabb) -> f64 {
    (a.min - b.max).max(b.min - a.max).max(Vec3::ZERO).length()
}
