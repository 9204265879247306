//! Forward kinematics and site Jacobians of a scene, for solvers.

use mujoco_rs::prelude::{MjData, MjtGeomBase};
use nalgebra::Rotation3;

use super::{
    BodyId, ContactDepth, Data, GeomId, GeomSet, JointId, RobotJoint, Scene, Shape, SiteId,
    contact_depth,
};
use crate::math::{Vec3, rotation_from_xmat};

/// The signed distance between two geoms and the nearest points on each.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeomDistance {
    /// Signed distance \[m\]: positive apart, negative in penetration.
    pub distance: f64,
    /// Nearest point on the first geom, world frame \[m\].
    pub on_first: Vec3,
    /// Nearest point on the second geom, world frame \[m\].
    pub on_second: Vec3,
}

impl GeomDistance {
    /// Unit vector from the second geom's point to the first's, signed so that
    /// moving the first geom along it increases the distance: the gradient
    /// direction ∂d/∂p₁. `None` when the points coincide.
    pub fn separating_direction(&self) -> Option<Vec3> {
        let v = (self.on_first - self.on_second) * self.distance.signum();
        let n = v.norm();
        (n > 1e-9).then(|| v / n)
    }
}

/// A box in the world frame: centre \[m\], unit axes, half-sizes along them \[m\].
struct OrientedBox {
    centre: Vec3,
    axes: [Vec3; 3],
    half: [f64; 3],
}

impl OrientedBox {
    /// How far the box reaches from its centre along the unit direction u,
    /// Σₖ eₖ|u·rₖ| \[m\].
    fn reach(&self, u: &Vec3) -> f64 {
        self.axes
            .iter()
            .zip(self.half)
            .map(|(r, e)| e * u.dot(r).abs())
            .sum()
    }
}

/// A scratch `mjData` for kinematic queries: set `qpos`, then read site poses
/// and Jacobians. No dynamics are computed.
pub struct Kinematics {
    data: Data,
}

impl Kinematics {
    /// Kinematics of `scene`, starting at its start configuration (poses and
    /// Jacobians current, as after [`Kinematics::set_qpos`]). Nothing beyond
    /// the kinematics is computed: no `mj_forward`, whose collision detection
    /// costs more than the kinematics many times over.
    pub fn new(scene: &Scene) -> Self {
        let mut kinematics = Self {
            data: MjData::new(scene.model().clone()),
        };
        kinematics.set_qpos(&scene.start().qpos);
        kinematics
    }

    /// Number of degrees of freedom `nv` (columns of a Jacobian).
    pub fn nv(&self) -> usize {
        self.data.model().ffi().nv as usize
    }

    /// The current `qpos`.
    pub fn qpos(&self) -> &[f64] {
        self.data.qpos()
    }

    /// Sets `qpos` (size `nq`) and runs `mj_kinematics` and `mj_comPos`, so that
    /// site poses and Jacobians are current.
    pub fn set_qpos(&mut self, qpos: &[f64]) {
        self.set_qpos_frames(qpos);
        self.data.com_pos();
    }

    /// Sets `qpos` (size `nq`) and runs `mj_kinematics` only: site poses and
    /// joint frames (so [`Kinematics::joint_motion`]) are current, the Jacobians
    /// of `mj_jac` are not.
    pub fn set_qpos_frames(&mut self, qpos: &[f64]) {
        self.data.qpos_mut().copy_from_slice(qpos);
        self.data.kinematics();
    }

    /// The motion of a point \[m\] fixed to a body that `joint` moves, per unit
    /// joint speed, world frame: (ṗ, ω). For a hinge with axis a through anchor
    /// c, ṗ = a × (p − c) [m/rad] and ω = a; for a slide, ṗ = a and ω = 0. These
    /// are the joint's columns of the point's Jacobian.
    pub fn joint_motion(&self, joint: &RobotJoint, point: &Vec3) -> (Vec3, Vec3) {
        let axis = Vec3::from(self.data.xaxis()[joint.id.0]);
        if joint.hinge {
            let anchor = Vec3::from(self.data.xanchor()[joint.id.0]);
            (axis.cross(&(point - anchor)), axis)
        } else {
            (axis, Vec3::zeros())
        }
    }

    /// World position of a site \[m\].
    pub fn site_position(&self, site: SiteId) -> Vec3 {
        Vec3::from(self.data.site_xpos()[site.0])
    }

    /// World orientation of a site.
    pub fn site_rotation(&self, site: SiteId) -> Rotation3<f64> {
        rotation_from_xmat(&self.data.site_xmat()[site.0])
    }

    /// The site's translational and rotational Jacobians (`mj_jacSite`), each
    /// 3 × nv, row-major, in the world frame: ṗ = Jp q̇ [m/s], ω = Jr q̇ [rad/s].
    pub fn site_jacobian(&self, site: SiteId) -> (Vec<f64>, Vec<f64>) {
        self.data.jac_site(true, true, site.0)
    }
}

impl Kinematics {
    /// Signed distance between geoms `a` and `b` (`mj_geomDistance`), searched up
    /// to `max` \[m\]; beyond `max` the distance reported is `max`. Exact for
    /// convex primitives and meshes (MuJoCo's convex collision).
    pub fn geom_distance(&mut self, a: GeomId, b: GeomId, max: f64) -> GeomDistance {
        let mut fromto = [0.0; 6];
        let distance = self.data.geom_distance(a.0, b.0, max, Some(&mut fromto));
        GeomDistance {
            distance,
            on_first: Vec3::new(fromto[0], fromto[1], fromto[2]),
            on_second: Vec3::new(fromto[3], fromto[4], fromto[5]),
        }
    }

    /// A lower bound on the distance between geoms `a` and `b` \[m\]: the
    /// largest of [`Kinematics::sphere_gap`], [`Kinematics::box_gap`] and
    /// [`Kinematics::support_gap`]. The broad phase: when it is at least t, so
    /// is the distance.
    pub fn bounding_gap(&self, a: GeomId, b: GeomId) -> f64 {
        self.sphere_gap(a, b)
            .max(self.box_gap(a, b))
            .max(self.support_gap(a, b))
    }

    /// Whether geoms `a` and `b` are at least `t` \[m\] apart by their bounds
    /// ([`Kinematics::bounding_gap`] ≥ t), tried cheapest first: spheres,
    /// boxes, supports.
    pub fn apart(&self, a: GeomId, b: GeomId, t: f64) -> bool {
        self.separation(a, b, t).is_some()
    }

    /// The first of the bounds of [`Kinematics::apart`] that reaches `t`, tried
    /// in the same order; `None` when none does.
    pub fn separation(&self, a: GeomId, b: GeomId, t: f64) -> Option<f64> {
        let sphere = self.sphere_gap(a, b);
        if sphere >= t {
            return Some(sphere);
        }
        let boxes = self.box_separation(a, b, t);
        if boxes >= t {
            return Some(boxes);
        }
        let support = self.support_gap(a, b);
        (support >= t).then_some(support)
    }

    /// A lower bound on the distance between geoms `a` and `b` \[m\] from their
    /// exact support functions ([`Kinematics::geom_support`]) along the unit
    /// u from b's centre to a's: −h_a(−u) − h_b(u), how far apart their
    /// projections onto u lie. −∞ when the centres coincide or a geom has no
    /// support function (planes, height fields, SDFs).
    pub fn support_gap(&self, a: GeomId, b: GeomId) -> f64 {
        let xpos = self.data.geom_xpos();
        let Some(u) = (Vec3::from(xpos[a.0]) - Vec3::from(xpos[b.0])).try_normalize(1e-12) else {
            return f64::NEG_INFINITY;
        };
        match (self.geom_support(a, &-u), self.geom_support(b, &u)) {
            (Some(ha), Some(hb)) => -ha - hb,
            _ => f64::NEG_INFINITY,
        }
    }

    /// A lower bound on the distance between geoms `a` and `b` \[m\] from their
    /// bounding spheres (centre x, radius `geom_rbound` r): ‖x_a − x_b‖ − r_a − r_b;
    /// with a plane (point x_p, normal n its local z) and another geom,
    /// n·(x − x_p) − r, the sphere's height above it; −∞ for two planes.
    pub fn sphere_gap(&self, a: GeomId, b: GeomId) -> f64 {
        let rbound = self.data.model().geom_rbound();
        let xpos = self.data.geom_xpos();
        match (self.plane_normal(a), self.plane_normal(b)) {
            (Some(_), Some(_)) => f64::NEG_INFINITY,
            (Some(n), None) => {
                n.dot(&(Vec3::from(xpos[b.0]) - Vec3::from(xpos[a.0]))) - rbound[b.0]
            }
            (None, Some(n)) => {
                n.dot(&(Vec3::from(xpos[a.0]) - Vec3::from(xpos[b.0]))) - rbound[a.0]
            }
            (None, None) => {
                let centres = Vec3::from(xpos[a.0]) - Vec3::from(xpos[b.0]);
                centres.norm() - rbound[a.0] - rbound[b.0]
            }
        }
    }

    /// A lower bound on the distance between geoms `a` and `b` \[m\] from their
    /// oriented bounding boxes (`geom_aabb` in each geom's frame: centre c,
    /// half-sizes e, axes rₖ): the largest separation of the two boxes'
    /// projections, |u·(c_a − c_b)| − Σₖ e_{a,k}|u·r_{a,k}| − Σₖ e_{b,k}|u·r_{b,k}|,
    /// over the unit axes u along the centre line and the six box axes
    /// (each a separating-axis bound, since ‖p − q‖ ≥ u·(p − q)); with a plane
    /// (point x_p, normal n), n·(c − x_p) − Σₖ eₖ|n·rₖ|, the box's height above
    /// it; −∞ for two planes.
    pub fn box_gap(&self, a: GeomId, b: GeomId) -> f64 {
        self.box_separation(a, b, f64::INFINITY)
    }

    /// [`Kinematics::box_gap`], or the first separation found that reaches
    /// `stop` (the axes tried in order, the centre line first).
    fn box_separation(&self, a: GeomId, b: GeomId, stop: f64) -> f64 {
        let (pa, pb) = (self.plane_normal(a), self.plane_normal(b));
        match (pa, pb) {
            (Some(_), Some(_)) => f64::NEG_INFINITY,
            (Some(n), None) | (None, Some(n)) => {
                let (plane, other) = if pa.is_some() { (a, b) } else { (b, a) };
                let bx = self.bounding_box(other);
                n.dot(&(bx.centre - Vec3::from(self.data.geom_xpos()[plane.0]))) - bx.reach(&n)
            }
            (None, None) => {
                let (ba, bb) = (self.bounding_box(a), self.bounding_box(b));
                let between = ba.centre - bb.centre;
                let line = between.try_normalize(1e-12);
                let mut largest = f64::NEG_INFINITY;
                for u in line.iter().chain(&ba.axes).chain(&bb.axes) {
                    largest = largest.max(u.dot(&between).abs() - ba.reach(u) - bb.reach(u));
                    if largest >= stop {
                        break;
                    }
                }
                largest
            }
        }
    }

    /// A plane geom's world normal (its local z), `None` for any other geom.
    fn plane_normal(&self, g: GeomId) -> Option<Vec3> {
        (self.data.model().geom_type()[g.0] == MjtGeomBase::mjGEOM_PLANE).then(|| {
            let m = self.data.geom_xmat()[g.0];
            Vec3::new(m[2], m[5], m[8])
        })
    }

    /// The world position of `local`, a point in geom `g`'s frame.
    pub fn geom_point(&self, g: GeomId, local: &Vec3) -> Vec3 {
        let m = self.data.geom_xmat()[g.0];
        let r = nalgebra::Matrix3::new(m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8]);
        Vec3::from(self.data.geom_xpos()[g.0]) + r * local
    }

    /// The geom's `geom_aabb` in the world frame.
    fn bounding_box(&self, g: GeomId) -> OrientedBox {
        let m = self.data.geom_xmat()[g.0];
        let [cx, cy, cz, ex, ey, ez] = self.data.model().geom_aabb()[g.0];
        let axes = [0, 1, 2].map(|k| Vec3::new(m[k], m[3 + k], m[6 + k]));
        OrientedBox {
            centre: Vec3::from(self.data.geom_xpos()[g.0])
                + axes[0] * cx
                + axes[1] * cy
                + axes[2] * cz,
            axes,
            half: [ex, ey, ez],
        }
    }

    /// The gradient ∂d/∂q (size nv) of a signed distance between two geoms at
    /// their nearest points (see [`GeomDistance`]): sᵀ(J_a(p_a) − J_b(p_b)),
    /// s the separating direction and J_a, J_b the translational Jacobians of
    /// the nearest points fixed to each geom's body. `None` when the points
    /// coincide (s undefined).
    pub fn distance_gradient(&self, d: &GeomDistance, a: GeomId, b: GeomId) -> Option<Vec<f64>> {
        let s = d.separating_direction()?;
        let nv = self.nv();
        let ja = self.point_jacobian(&d.on_first, self.geom_body(a));
        let jb = self.point_jacobian(&d.on_second, self.geom_body(b));
        Some(
            (0..nv)
                .map(|c| {
                    (0..3)
                        .map(|k| s[k] * (ja[k * nv + c] - jb[k * nv + c]))
                        .sum()
                })
                .collect(),
        )
    }

    /// The support function of a geom at the current configuration,
    /// h(u) = max{u·x : x in the geom} \[m\] for a unit world direction u: how
    /// far the geom reaches along u. With the geom's centre c and rotation R,
    /// h(u) = u·c + h₀(Rᵀu), h₀ the primitive's [`Shape::support`](super::Shape::support)
    /// at its compiled size, or maxₖ v·xₖ over a mesh's vertices xₖ (MuJoCo
    /// collides with their convex hull). The width of the geom across u is
    /// h(u) + h(−u). `None` for planes, height fields and SDFs.
    pub fn geom_support(&self, geom: GeomId, u: &Vec3) -> Option<f64> {
        let model = self.data.model();
        let g = geom.0;
        let centre = Vec3::from(self.data.geom_xpos()[g]);
        let v = rotation_from_xmat(&self.data.geom_xmat()[g]).transpose() * u;
        let size = model.geom_size()[g];
        let [a, b, _] = size;
        let primitive = match model.geom_type()[g] {
            MjtGeomBase::mjGEOM_SPHERE => Some(Shape::Sphere { radius: a }),
            MjtGeomBase::mjGEOM_CAPSULE => Some(Shape::Capsule {
                radius: a,
                half_length: b,
            }),
            MjtGeomBase::mjGEOM_CYLINDER => Some(Shape::Cylinder {
                radius: a,
                half_height: b,
            }),
            MjtGeomBase::mjGEOM_ELLIPSOID => Some(Shape::Ellipsoid { radii: size }),
            MjtGeomBase::mjGEOM_BOX => Some(Shape::Box { half_extents: size }),
            _ => None,
        };
        let local = match (primitive, model.geom_type()[g]) {
            (Some(shape), _) => shape.support(v.into()),
            (None, MjtGeomBase::mjGEOM_MESH) => {
                let mesh = usize::try_from(model.geom_dataid()[g]).ok()?;
                let start = model.mesh_vertadr()[mesh] as usize;
                let count = model.mesh_vertnum()[mesh] as usize;
                model.mesh_vert()[start..start + count]
                    .iter()
                    .map(|x| v.dot(&Vec3::new(x[0].into(), x[1].into(), x[2].into())))
                    .fold(f64::NEG_INFINITY, f64::max)
            }
            _ => return None,
        };
        Some(u.dot(&centre) + local)
    }

    /// The support function of the union of `geoms`, maxᵢ hᵢ(u) \[m\]
    /// ([`Kinematics::geom_support`]); `None` when one of them has none.
    pub fn union_support(&self, geoms: &[GeomId], u: &Vec3) -> Option<f64> {
        geoms
            .iter()
            .map(|&g| self.geom_support(g, u))
            .try_fold(f64::NEG_INFINITY, |h, hg| Some(h.max(hg?)))
    }

    /// Whether `joint` moves `site`: the joint's body is the site's body or one
    /// of its ancestors.
    pub fn joint_moves_site(&self, joint: JointId, site: SiteId) -> bool {
        let body = self.data.model().site_bodyid()[site.0];
        self.joint_moves_body(joint, BodyId(body as usize))
    }

    /// Whether `joint` moves `body`: the joint's body is `body` or one of its
    /// ancestors.
    pub fn joint_moves_body(&self, joint: JointId, body: BodyId) -> bool {
        let model = self.data.model();
        let moved = model.jnt_bodyid()[joint.0];
        let parent = model.body_parentid();
        let mut b = body.0 as i32;
        loop {
            if b == moved {
                return true;
            }
            if b == 0 {
                return false;
            }
            b = parent[b as usize];
        }
    }

    /// World position of a body's frame \[m\].
    pub fn body_position(&self, body: BodyId) -> Vec3 {
        Vec3::from(self.data.xpos()[body.0])
    }

    /// World position of a body's centre of mass \[m\] (`xipos`).
    pub fn body_com(&self, body: BodyId) -> Vec3 {
        Vec3::from(self.data.xipos()[body.0])
    }

    /// World pose of a body's frame: position \[m\] and orientation `(w, x, y, z)`.
    pub fn body_pose(&self, body: BodyId) -> ([f64; 3], [f64; 4]) {
        (self.data.xpos()[body.0], self.data.xquat()[body.0])
    }

    /// The body a geom is fixed to.
    pub fn geom_body(&self, geom: GeomId) -> BodyId {
        BodyId(self.data.model().geom_bodyid()[geom.0] as usize)
    }

    /// The robot's overlap with everything else at `qpos` (size `nq`), from
    /// MuJoCo's own collision detection (`mj_fwdPosition`), as validation
    /// measures it before the close ([`ROBOT_OVERLAP_TOLERANCE`]).
    ///
    /// [`ROBOT_OVERLAP_TOLERANCE`]: super::ROBOT_OVERLAP_TOLERANCE
    pub fn robot_overlap(&mut self, qpos: &[f64], robot: &GeomSet) -> ContactDepth {
        self.data.qpos_mut().copy_from_slice(qpos);
        self.data.fwd_position();
        contact_depth(&self.data, robot, &robot.complement())
    }

    /// Translational Jacobian (3 × nv, row-major, world frame) of a point \[m\]
    /// fixed to `body` (`mj_jac`): ṗ = J q̇.
    pub fn point_jacobian(&self, point: &Vec3, body: BodyId) -> Vec<f64> {
        self.data
            .jac(true, false, &[point.x, point.y, point.z], body.0)
            .0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{ObjectSpec, geom_name};

    /// The object's width h(u) + h(−u) along a world direction, and h(u) − u·c.
    fn object_support(spec: &str, yaw: f64, u: Vec3) -> (f64, f64) {
        let spec = ObjectSpec::parse(spec).unwrap();
        let centre = spec.world_position();
        let half = yaw / 2.0;
        let spec = spec
            .with_pose(centre, Some([half.cos(), 0.0, 0.0, half.sin()]))
            .unwrap();
        let scene = Scene::build(&spec).unwrap();
        let mut kin = Kinematics::new(&scene);
        kin.set_qpos_frames(&scene.start().qpos);
        let geoms = &scene.handles().object.as_ref().unwrap().geoms;
        let h = |u: &Vec3| kin.union_support(geoms, u).unwrap();
        (h(&u) + h(&-u), h(&u) - u.dot(&Vec3::from(centre)))
    }

    /// The broad phase's bounds never exceed the distance, between every hand
    /// geom and every part of the decomposed mug and the table, with the hand
    /// open at the start and closed on the mug (a synthesised grasp); the box
    /// bound is the tighter for the table's pairs (its sphere is as wide as
    /// the table), and the support bound for some of the mug's.
    #[test]
    fn bounding_gaps_bound_the_distance_from_below() {
        let scene = Scene::build(&ObjectSpec::parse("mug").unwrap()).unwrap();
        let grasp = crate::synthesis::synthesize(&scene, &Default::default()).unwrap();
        assert!(grasp.success, "{:?}", grasp.reason);
        let h = scene.handles();
        let (table, parts) = (h.table.unwrap(), &h.object.as_ref().unwrap().geoms);
        let mut kin = Kinematics::new(&scene);
        let (mut boxes, mut supports) = (0, 0);
        for q in [&scene.start().qpos, &grasp.qpos] {
            kin.set_qpos_frames(q);
            for &a in &h.hand_geoms {
                for &b in parts.iter().chain([&table]) {
                    let d = kin.geom_distance(a, b, 10.0).distance;
                    let bounds = [
                        kin.sphere_gap(a, b),
                        kin.box_gap(a, b),
                        kin.support_gap(a, b),
                    ];
                    assert!(
                        bounds.iter().all(|&g| g <= d + 1e-12),
                        "{a:?}, {b:?}: {bounds:?} > {d}"
                    );
                    let best = bounds.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    assert_eq!(kin.bounding_gap(a, b), best);
                    assert_eq!(kin.apart(a, b, d), best >= d);
                    boxes += usize::from(b == table && bounds[1] > bounds[0] + 0.1);
                    supports += usize::from(b != table && bounds[2] > bounds[1].max(bounds[0]));
                }
            }
        }
        assert_eq!(boxes, 2 * h.hand_geoms.len());
        assert!(supports > 0);
    }

    /// The robot at the start overlaps nothing; its shoulder bent down puts
    /// an arm link into the pedestal, and the deepest pair names both.
    #[test]
    fn the_robot_overlap_finds_an_arm_link_in_the_world() {
        let scene = Scene::build(&ObjectSpec::builtin("ball").unwrap()).unwrap();
        let (model, h) = (scene.model(), scene.handles());
        let robot = GeomSet::robot(model, h);
        let mut kin = Kinematics::new(&scene);
        let mut q = scene.start().qpos.clone();
        let clear = kin.robot_overlap(&q, &robot);
        assert!(clear.penetration < super::super::ROBOT_OVERLAP_TOLERANCE);
        q[h.joint_by_name("right_j1").unwrap().qpos_adr] = 0.9;
        let bent = kin.robot_overlap(&q, &robot);
        assert!(bent.penetration > 0.1, "{bent:?}");
        let [a, b] = bent.deepest.unwrap();
        let names = (geom_name(model, a), geom_name(model, b));
        assert_eq!(names, ("right_l4_collision".into(), "pedestal".into()));
    }

    #[test]
    fn support_of_each_primitive_matches_its_closed_form() {
        let diagonal = Vec3::new(1.0, 1.0, 0.0).normalize();
        let (yaw, c, s) = (0.3_f64, 0.3_f64.cos(), 0.3_f64.sin());
        let cases = [
            ("sphere:r=0.04", 0.0, diagonal, 0.04),
            (
                "box:hx=0.03,hy=0.02,hz=0.05",
                yaw,
                Vec3::x(),
                0.03 * c + 0.02 * s,
            ),
            ("box:hx=0.03,hy=0.02,hz=0.05", 0.0, Vec3::z(), 0.05),
            (
                "cylinder:r=0.03,h=0.12",
                0.0,
                Vec3::new(0.6, 0.0, 0.8),
                0.03 * 0.6 + 0.06 * 0.8,
            ),
            ("capsule:r=0.03,h=0.05", 0.0, Vec3::z(), 0.055),
            (
                "ellipsoid:a=0.04,b=0.03,c=0.05",
                yaw,
                Vec3::x(),
                (0.04f64 * c).hypot(0.03 * s),
            ),
        ];
        for (spec, yaw, u, expected) in cases {
            let (width, reach) = object_support(spec, yaw, u);
            assert!(
                (reach - expected).abs() < 1e-9,
                "{spec} along {u:?}: {reach} ≠ {expected}"
            );
            assert!(
                (width - 2.0 * expected).abs() < 1e-9,
                "{spec}: width {width}"
            );
        }
    }
}
