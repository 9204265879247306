//! The check against fake contacts: a hand touching one of the object's convex
//! parts where the part bridges a concavity touches nothing real.

use nalgebra::Vector3;

use super::report::{SurfaceCheck, SurfaceContact};
use crate::math::rotation_from_xmat;
use crate::scene::{Data, GeomId, GeomSet, ObjectHandles, ObjectSurface, geom_name};

/// The hand–object contacts in `data` (as of its last step), each with the
/// distance of its point, taken into the object's frame, to `surface` \[m\]:
/// d = dist(Rᵀ(p − x)) with (x, R) the object body's pose.
pub(super) fn check_surface(
    data: &Data,
    hand: &GeomSet,
    object: &ObjectHandles,
    surface: &ObjectSurface,
) -> SurfaceCheck {
    let model = data.model();
    let x = Vector3::from(data.xpos()[object.body.0]);
    let r = rotation_from_xmat(&data.xmat()[object.body.0]);
    let is_object = |g: i32| g >= 0 && object.geoms.contains(&GeomId(g as usize));
    let contacts: Vec<SurfaceContact> = data
        .contact()
        .iter()
        .filter_map(|c| {
            let hand_geom = match (is_object(c.geom1), is_object(c.geom2)) {
                (true, false) => c.geom2,
                (false, true) => c.geom1,
                _ => return None,
            };
            if hand_geom < 0 || !hand.contains(GeomId(hand_geom as usize)) {
                return None;
            }
            let local = r.transpose() * (Vector3::from(c.pos) - x);
            Some(SurfaceContact {
                geom: geom_name(model, GeomId(hand_geom as usize)),
                distance: surface.distance(local.into()),
            })
        })
        .collect();
    let max_distance = contacts.iter().map(|c| c.distance).fold(0.0, f64::max);
    SurfaceCheck {
        contacts,
        max_distance,
    }
}
