//! A composed scene redrawn for another draw of its object (scale, pose, mass,
//! friction), without composing and compiling the whole scene again: what a
//! dataset does for every grasp.

use std::cell::RefCell;
use std::mem::Discriminant;
use std::sync::{Arc, OnceLock};

use mujoco_rs::mujoco_c::{
    mj_deleteData, mj_kinematics, mj_makeData, mj_resetData, mj_setConst, mjData, mjModel,
    mjStatistic,
};
use mujoco_rs::prelude::{MjModel, MjSpec, MjtGeomBase, MjtObjBase};

use super::compose::{self, START_KEY};
use super::handles::OBJECT;
use super::object::{ObjectSpec, Shape};
use super::{Scene, SceneError, SceneSource, Start};

/// The `top` camera of the composed world, placed from the object's position.
const TOP_CAMERA: &str = "top";

impl Scene {
    /// This scene with `object` in place of its object, or `None` when it must
    /// be composed afresh ([`Scene::build`]): this scene was not composed by
    /// `Scene::build`, or the two objects are not one primitive part of the
    /// same kind each ([`ObjectSpec::primitive_kind`]; meshes are not redrawn).
    ///
    /// The redrawn model is the one `Scene::build(object)` compiles, byte for
    /// byte in MuJoCo's binary form (MJB, checked by the tests), with the same
    /// handles and start: a copy of this model with the object's compiled size,
    /// bounding volumes, mass, inertia, friction and pose taken from a model of
    /// the object alone, the `top` camera and the start keyframe moved with it,
    /// and MuJoCo's constants at `qpos0` recomputed (`mj_setConst`) as its
    /// compiler does. [`Scene::mjcf`] is composed only when first asked for.
    pub fn redrawn(&self, object: &ObjectSpec) -> Result<Option<Scene>, SceneError> {
        let (Some(old), SceneSource::Composed { .. }) = (&self.object, &self.source) else {
            return Ok(None);
        };
        let kind = object.primitive_kind();
        if kind.is_none() || kind != old.primitive_kind() {
            return Ok(None);
        }
        let Some(o) = self.handles.object.as_ref() else {
            return Ok(None);
        };
        if self.model.ffi().nflex != 0 || self.model.ffi().nhfield != 0 {
            return Ok(None); // the statistics below do not cover them
        }
        super::logging::route_mujoco_messages();
        let alone = object_alone(object)?;
        let mut model: MjModel = (*self.model).clone();
        let (b, g) = (o.body.0, o.geoms[0].0);
        // The object alone: body 1, geom 0, its free joint's qpos at 0.
        if alone.ffi().nbody != 2 || alone.ffi().ngeom != 1 || alone.ffi().nq != 7 {
            return Err(SceneError::Internal(
                "the object alone is one body, geom and free joint",
            ));
        }
        let (bvh_from, bvh_n) = (
            alone.body_bvhadr()[1] as usize,
            alone.body_bvhnum()[1] as usize,
        );
        let bvh_to = model.body_bvhadr()[b] as usize;
        if model.body_bvhnum()[b] as usize != bvh_n {
            return Ok(None);
        }
        model.geom_size_mut()[g] = alone.geom_size()[0];
        model.geom_aabb_mut()[g] = alone.geom_aabb()[0];
        model.geom_rbound_mut()[g] = alone.geom_rbound()[0];
        model.geom_friction_mut()[g] = alone.geom_friction()[0];
        model.body_pos_mut()[b] = alone.body_pos()[1];
        model.body_quat_mut()[b] = alone.body_quat()[1];
        model.body_ipos_mut()[b] = alone.body_ipos()[1];
        model.body_iquat_mut()[b] = alone.body_iquat()[1];
        model.body_mass_mut()[b] = alone.body_mass()[1];
        model.body_inertia_mut()[b] = alone.body_inertia()[1];
        model.bvh_aabb_mut()[bvh_to..bvh_to + bvh_n]
            .copy_from_slice(&alone.bvh_aabb()[bvh_from..bvh_from + bvh_n]);
        let q = o.qpos_adr;
        model.qpos0_mut()[q..q + 7].copy_from_slice(&alone.qpos0()[..7]);
        model.qpos_spring_mut()[q..q + 7].copy_from_slice(&alone.qpos_spring()[..7]);
        if let Some(cam) = model.name_to_id(MjtObjBase::mjOBJ_CAMERA, TOP_CAMERA) {
            let p = object.world_position();
            // As the world's MJCF writes it (exact: Rust prints an f64 so
            // that it parses back to itself).
            model.cam_pos_mut()[cam][..2].copy_from_slice(&[p[0] - 0.25, p[1]]);
        }
        let start = Start::posture(&model, &self.handles, &self.arm_start(), object)?;
        let nq = model.ffi().nq as usize;
        let key =
            model
                .name_to_id(MjtObjBase::mjOBJ_KEY, START_KEY)
                .ok_or(SceneError::Internal(
                    "the composed scene has its start keyframe",
                ))?;
        model.key_qpos_mut()[key * nq..(key + 1) * nq].copy_from_slice(&start.qpos);
        set_constants(&mut model)?;
        Ok(Some(Scene {
            model: Arc::new(model),
            handles: self.handles.clone(),
            hand: self.hand.clone(),
            start,
            mjcf: OnceLock::new(),
            object: Some(object.clone()),
            container: self.container.clone(),
            source: self.source.clone(),
        }))
    }

    /// The MJCF of a redrawn scene, composed on demand (the text
    /// [`Scene::build`] would have kept); a comment saying why if it cannot be.
    pub(super) fn composed_mjcf(&self) -> String {
        let (Some(object), Some(container)) = (&self.object, &self.container) else {
            return "<!-- no MJCF: the scene has no composed object -->".into();
        };
        let Some(arm) = self.arm() else {
            return "<!-- no MJCF: the scene has no composed robot -->".into();
        };
        compose::compose(object, container, &self.hand, arm, &self.arm_start())
            .map(|c| c.mjcf)
            .unwrap_or_else(|e| format!("<!-- no MJCF: {e} -->"))
    }
}

thread_local! {
    /// This thread's specs of an object alone, one per primitive kind, as
    /// first parsed (never compiled), which [`object_alone`] copies.
    static ALONE: RefCell<Vec<(Discriminant<Shape>, MjSpec)>> = const { RefCell::new(Vec::new()) };
}

/// The object alone in a world, compiled as the composed scene compiles it
/// (same compiler settings, same material): this thread's spec of its
/// primitive kind ([`ALONE`], parsed from [`object_alone_mjcf`] the first
/// time) copied, with the object's numbers set in it ([`set_object`]).
fn object_alone(object: &ObjectSpec) -> Result<MjModel, SceneError> {
    let kind = (object.primitive_kind()).ok_or(SceneError::Internal(
        "a redrawn object is one primitive part",
    ))?;
    ALONE.with_borrow_mut(|specs| {
        let at = match specs.iter().position(|(k, _)| *k == kind) {
            Some(at) => at,
            None => {
                let spec = compose::parse(&object_alone_mjcf(object)?, "object")?;
                specs.push((kind, spec));
                specs.len() - 1
            }
        };
        let mut spec = (specs[at].1.try_clone())
            .map_err(|e| SceneError::Model(format!("copying the object's spec: {e}")))?;
        set_object(&mut spec, object)?;
        compose::compile(&mut spec)
    })
}

/// The MJCF of the object alone in a world.
fn object_alone_mjcf(object: &ObjectSpec) -> Result<String, SceneError> {
    Ok(format!(
        r#"<mujoco model="object">
  <compiler angle="radian" autolimits="true"/>
  <asset>
    <material name="object" rgba="0.95 0.75 0.1 1"/>
    {asset}
  </asset>
  <worldbody>
    {body}
  </worldbody>
</mujoco>
"#,
        asset = object.asset_mjcf(),
        body = object.body_mjcf()?,
    ))
}

/// Sets in `spec`, an object alone of the same primitive kind parsed from
/// [`object_alone_mjcf`], what differs between objects of that kind, to the
/// numbers [`ObjectSpec::body_mjcf`] writes (which parse back to themselves):
/// the geom's sizes, mass and sliding friction, the body's pose.
fn set_object(spec: &mut MjSpec, object: &ObjectSpec) -> Result<(), SceneError> {
    let [part] = &object.parts[..] else {
        return Err(SceneError::Internal("a redrawn object is one part"));
    };
    let sizes = part.shape.sizes();
    let geom = (spec.geom_mut(OBJECT)).ok_or(SceneError::Internal("the object's geom"))?;
    geom.size_mut()[..sizes.len()].copy_from_slice(&sizes);
    geom.set_mass(object.mass);
    geom.friction_mut()[0] = object.friction;
    let body = (spec.body_mut(OBJECT)).ok_or(SceneError::Internal("the object's body"))?;
    body.pos_mut().copy_from_slice(&object.world_position());
    body.quat_mut().copy_from_slice(&object.quaternion);
    Ok(())
}

/// MuJoCo's constants at `qpos0` (`mj_setConst`) and the statistics its
/// compiler derives there (`stat`: centre, extent, mean size, mass and
/// inertia), as the compiler sets them.
fn set_constants(model: &mut MjModel) -> Result<(), SceneError> {
    // SAFETY: the model is valid and owned here; the data is made for it,
    // read only within its sizes, and freed right after.
    unsafe {
        let m = model.ffi_mut() as *mut mjModel;
        let d = mj_makeData(m);
        if d.is_null() {
            return Err(SceneError::Internal("mj_makeData failed"));
        }
        mj_setConst(m, d);
        mj_resetData(m, d);
        mj_kinematics(m, d);
        let stat = statistics(&*m, &*d);
        (*m).stat = stat;
        mj_deleteData(d);
    }
    Ok(())
}

/// The compiler's model statistics at the data's state (`qpos0`): the
/// bounding box of bodies, joint anchors, sites and geoms (centre and
/// extent), each body's size (its farthest joint anchor or geom bound from
/// its centre of mass), their mean, the mean body mass and the mean of
/// `dof_M0`, in MuJoCo's order of operations (no height fields or flexes:
/// the composed scene has none).
///
/// # Safety
/// `d` must be data of `m` after `mj_kinematics`.
unsafe fn statistics(m: &mjModel, d: &mjData) -> mjStatistic {
    let (nbody, njnt, nsite, ngeom, nv) = (
        m.nbody as usize,
        m.njnt as usize,
        m.nsite as usize,
        m.ngeom as usize,
        m.nv as usize,
    );
    // SAFETY (for every slice): MuJoCo's arrays of these sizes.
    let v3 = |p: *const f64, n: usize| unsafe { std::slice::from_raw_parts(p, 3 * n) };
    let (xpos, xipos) = (v3(d.xpos, nbody), v3(d.xipos, nbody));
    let (xanchor, site_xpos, geom_xpos) = (
        v3(d.xanchor, njnt),
        v3(d.site_xpos, nsite),
        v3(d.geom_xpos, ngeom),
    );
    let ints = |p: *const i32, n: usize| unsafe { std::slice::from_raw_parts(p, n) };
    let (rbound, size) = unsafe {
        (
            std::slice::from_raw_parts(m.geom_rbound, ngeom),
            std::slice::from_raw_parts(m.geom_size, 3 * ngeom),
        )
    };
    let geom_type = ints(m.geom_type, ngeom);
    let (jnt_body, parent) = (ints(m.jnt_bodyid, njnt), ints(m.body_parentid, nbody));
    let (geomadr, geomnum) = (ints(m.body_geomadr, nbody), ints(m.body_geomnum, nbody));
    let mass = unsafe { std::slice::from_raw_parts(m.body_mass, nbody) };
    let at = |v: &[f64], i: usize| [v[3 * i], v[3 * i + 1], v[3 * i + 2]];
    let dist = |a: [f64; 3], b: [f64; 3]| {
        let e = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
        (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt()
    };
    let (mut lo, mut hi) = ([1e10; 3], [-1e10; 3]);
    let mut grow = |p: [f64; 3], r: f64| {
        for k in 0..3 {
            lo[k] = f64::min(lo[k], p[k] - r);
            hi[k] = f64::max(hi[k], p[k] + r);
        }
    };
    for i in 1..nbody {
        grow(at(xpos, i), 0.0);
        grow(at(xipos, i), 0.0);
    }
    for i in 0..njnt {
        grow(at(xanchor, i), 0.0);
    }
    for i in 0..nsite {
        grow(at(site_xpos, i), 0.0);
    }
    for i in 0..ngeom {
        let r = if rbound[i] > 0.0 {
            rbound[i]
        } else if geom_type[i] == MjtGeomBase::mjGEOM_PLANE as i32 {
            if size[3 * i] != 0.0 || size[3 * i + 1] != 0.0 {
                f64::max(size[3 * i], size[3 * i + 1]) * 0.1
            } else {
                1.0
            }
        } else {
            0.0
        };
        grow(at(geom_xpos, i), r);
    }
    let mut stat = m.stat.clone();
    for k in 0..3 {
        stat.center[k] = (lo[k] + hi[k]) * 0.5;
    }
    if hi[0] > lo[0] {
        stat.extent = f64::max(
            1e-5,
            f64::max(hi[0] - lo[0], f64::max(hi[1] - lo[1], hi[2] - lo[2])),
        );
    }
    let mut body = vec![0.0; nbody];
    for (i, &b) in jnt_body.iter().enumerate() {
        let b = b as usize;
        body[b] = f64::max(body[b], dist(at(xipos, b), at(xanchor, i)));
        let p = parent[b] as usize;
        body[p] = f64::max(body[p], dist(at(xipos, p), at(xanchor, i)));
    }
    body[0] = 0.0;
    for i in 1..nbody {
        let geoms = rbound.iter().enumerate();
        for (g, &r) in geoms.skip(geomadr[i] as usize).take(geomnum[i] as usize) {
            if r > 0.0 {
                body[i] = f64::max(body[i], r + dist(at(xipos, i), at(geom_xpos, g)));
            }
        }
    }
    if nbody > 1 {
        stat.meansize = 0.0;
        for b in body.iter_mut().skip(1) {
            *b = f64::max(*b, 1e-5);
            stat.meansize += *b / (nbody - 1) as f64;
        }
        stat.meanmass = mass[1..].iter().sum::<f64>() / (nbody - 1) as f64;
    }
    stat.extent = f64::max(stat.extent, 2.0 * stat.meansize);
    if nv > 0 {
        let m0 = unsafe { std::slice::from_raw_parts(m.dof_M0, nv) };
        stat.meaninertia = m0.iter().sum::<f64>() / nv as f64;
    }
    stat
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mjb(model: &MjModel) -> Vec<u8> {
        let mut buffer = vec![0u8; model.size()];
        model.save_to_buffer(&mut buffer).unwrap();
        buffer
    }

    /// Every primitive, rescaled, moved, turned, heavier and slipperier: the
    /// redrawn model is byte for byte the one composed afresh.
    #[test]
    fn a_redrawn_scene_is_the_scene_composed_afresh() {
        for (i, spec) in [
            "ball",
            "cube",
            "cylinder:r=0.03,h=0.12",
            "box:hx=0.035,hy=0.03,hz=0.045",
            "capsule:r=0.025,h=0.08",
            "ellipsoid:a=0.04,b=0.03,c=0.035",
        ]
        .iter()
        .enumerate()
        {
            let base = ObjectSpec::parse(spec).unwrap();
            let template = Scene::build(&base).unwrap();
            let s = 0.9 + 0.037 * i as f64;
            let scaled = base.clone().with_scale(s).unwrap();
            let p = scaled.world_position();
            let yaw = 0.3 + i as f64;
            let object = scaled
                .with_pose(
                    [p[0] + 0.013, p[1] - 0.007, p[2]],
                    Some([(yaw / 2.0).cos(), 0.0, 0.0, (yaw / 2.0).sin()]),
                )
                .unwrap()
                .with_mass(0.05 + 0.07 * i as f64)
                .unwrap()
                .with_friction(0.6 + 0.1 * i as f64)
                .unwrap();
            let fresh = Scene::build(&object).unwrap();
            let redrawn = template.redrawn(&object).unwrap().expect("a primitive");
            assert!(
                mjb(redrawn.model()) == mjb(fresh.model()),
                "{spec}: models differ"
            );
            assert_eq!(redrawn.start(), fresh.start(), "{spec}");
            assert_eq!(redrawn.object(), fresh.object(), "{spec}");
            assert_eq!(redrawn.mjcf(), fresh.mjcf(), "{spec}");
        }
    }

    /// The second and later objects of a kind on a thread, whose object
    /// alone is the first one's spec with their numbers set, are redrawn
    /// byte for byte as composed afresh too.
    #[test]
    fn objects_redrawn_after_the_first_of_their_kind_are_composed_afresh() {
        let template = Scene::build(&ObjectSpec::builtin("cube").unwrap()).unwrap();
        for k in 0..3 {
            let s = 0.85 + 0.11 * k as f64;
            let base = ObjectSpec::parse("box:hx=0.035,hy=0.03,hz=0.045").unwrap();
            let scaled = base.with_scale(s).unwrap();
            let p = scaled.world_position();
            let yaw = 0.7 * k as f64 - 0.4;
            let object = (scaled.with_pose(
                [p[0] - 0.01 * k as f64, p[1] + 0.02, p[2]],
                Some([(yaw / 2.0).cos(), 0.0, 0.0, (yaw / 2.0).sin()]),
            ))
            .and_then(|o| o.with_mass(0.1 + 0.13 * k as f64))
            .and_then(|o| o.with_friction(0.5 + 0.2 * k as f64))
            .unwrap();
            let fresh = Scene::build(&object).unwrap();
            let redrawn = template.redrawn(&object).unwrap().expect("a box");
            assert!(mjb(redrawn.model()) == mjb(fresh.model()), "box {k}");
            assert_eq!(redrawn.start(), fresh.start(), "box {k}");
        }
    }

    /// A template serves every object of its kind: the cube's scene redrawn
    /// for a box and a sphere's for the ball.
    #[test]
    fn a_template_serves_other_objects_of_its_kind() {
        for (template, spec) in [
            ("cube", "box:hx=0.035,hy=0.03,hz=0.045"),
            ("sphere:r=0.02", "ball"),
        ] {
            let template = Scene::build(&ObjectSpec::parse(template).unwrap()).unwrap();
            let object = ObjectSpec::parse(spec).unwrap().with_scale(1.07).unwrap();
            let fresh = Scene::build(&object).unwrap();
            let redrawn = template.redrawn(&object).unwrap().expect("the same kind");
            assert!(
                mjb(redrawn.model()) == mjb(fresh.model()),
                "{spec}: models differ"
            );
            assert_eq!(redrawn.start(), fresh.start(), "{spec}");
        }
    }

    #[test]
    fn other_shapes_and_scenes_are_not_redrawn() {
        let ball = Scene::build(&ObjectSpec::builtin("ball").unwrap()).unwrap();
        let cube = ObjectSpec::builtin("cube").unwrap();
        assert!(ball.redrawn(&cube).unwrap().is_none());
        let root = [0.9, -0.2, 1.05, 1.0, 0.0, 0.0, 0.0];
        let floating = Scene::floating(&cube, &root).unwrap();
        assert!(floating.redrawn(&cube).unwrap().is_none());
    }
}
