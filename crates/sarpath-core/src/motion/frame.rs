//! The frame a move is solved in: orthonormal rows, the first along the
//! move's chord (or velocity), the second towards a second direction's
//! part across it.

use crate::Vec3;

/// Orthonormal rows: along `first` (x where it is zero), then towards
/// `towards`'s part across it (any direction across where it has none).
pub fn frame_of(first: Vec3, towards: Vec3) -> [Vec3; 3] {
    let n = first.length();
    let e1 = if n > 0.0 { first / n } else { Vec3::X };
    let mut across = towards - towards.dot(e1) * e1;
    if across.length() <= 1e-9 * towards.length().max(1.0) {
        let a = e1.abs();
        // the first of the smallest components, as numpy's argmin picks it
        let k = if a.x <= a.y && a.x <= a.z { 0 } else if a.y <= a.z { 1 } else { 2 };
        let mut axis = Vec3::ZERO;
        axis[k] = 1.0;
        across = axis - axis.dot(e1) * e1;
    }
    let e2 = across / across.length();
    [e1, e2, e1.cross(e2)]
}

/// `v` in the frame's axes (the frame's rows times `v`).
pub fn into_frame(frame: &[Vec3; 3], v: Vec3) -> Vec3 {
    Vec3::new(frame[0].dot(v), frame[1].dot(v), frame[2].dot(v))
}
