//! The open-top container that objects are placed into.

use mujoco_rs::prelude::{MjModel, MjtObjBase};

use super::handles::CONTAINER;
use super::object::{TABLE_TOP_Z, fmt_list};

/// An open-top box standing on the table: a floor plate and four walls.
/// All lengths in metres, in the world frame (the container is not rotated).
#[derive(Debug, Clone, PartialEq)]
pub struct ContainerSpec {
    /// Centre of the container's floor in the table plane (world x, y).
    pub center_xy: [f64; 2],
    /// Half of the inner width (the inner floor is a square of side 2·`inner_half`).
    pub inner_half: f64,
    /// Wall (and floor) thickness.
    pub wall: f64,
    /// Height of the rim above the table top.
    pub height: f64,
}

impl Default for ContainerSpec {
    /// A 0.16 m × 0.16 m × 0.10 m box on the table, 0.42 m from the object's spot
    /// along +y, within the arm's reach.
    fn default() -> Self {
        Self {
            center_xy: [0.85, 0.22],
            inner_half: 0.08,
            wall: 0.01,
            height: 0.10,
        }
    }
}

impl ContainerSpec {
    /// World z of the rim \[m\].
    pub fn rim_z(&self) -> f64 {
        TABLE_TOP_Z + self.height
    }

    /// Whether a world point lies inside the inner walls and below the rim.
    pub fn contains(&self, p: [f64; 3]) -> bool {
        let dx = (p[0] - self.center_xy[0]).abs();
        let dy = (p[1] - self.center_xy[1]).abs();
        dx < self.inner_half && dy < self.inner_half && p[2] > TABLE_TOP_Z && p[2] < self.rim_z()
    }

    /// The container of a compiled model, read back from what
    /// [`Self::body_mjcf`] wrote: the body `container` (a child of the world
    /// standing on the table top, z = [`TABLE_TOP_Z`]) gives the centre, its geom
    /// `container_floor` (half-sizes (a + t, a + t, t/2)) the inner half-width a
    /// and the wall thickness t, and `container_wall_px` (half-height h/2) the
    /// height h \[m\]. `None` when the model has no such container.
    pub(crate) fn from_model(model: &MjModel) -> Option<Self> {
        let body = model.name_to_id(MjtObjBase::mjOBJ_BODY, CONTAINER)?;
        let size = |name: &str| {
            let g = model.name_to_id(MjtObjBase::mjOBJ_GEOM, &format!("{CONTAINER}_{name}"))?;
            (model.geom_bodyid()[g] as usize == body).then(|| model.geom_size()[g])
        };
        let (floor, wall) = (size("floor")?, size("wall_px")?);
        let [x, y, z] = model.body_pos()[body];
        let on_table = model.body_parentid()[body] == 0 && (z - TABLE_TOP_Z).abs() < 1e-9;
        let wall_thickness = 2.0 * floor[2];
        on_table.then_some(Self {
            center_xy: [x, y],
            inner_half: floor[0] - wall_thickness,
            wall: wall_thickness,
            height: 2.0 * wall[2],
        })
    }

    /// The MJCF `<body name="container">` with its five box geoms.
    pub(crate) fn body_mjcf(&self) -> String {
        let (a, t, h) = (self.inner_half, self.wall, self.height);
        let outer = a + t;
        let box_geom = |name: &str, size: [f64; 3], pos: [f64; 3]| {
            format!(
                r#"<geom name="container_{name}" type="box" size="{}" pos="{}" material="container"/>"#,
                fmt_list(&size),
                fmt_list(&pos)
            )
        };
        let geoms = [
            box_geom("floor", [outer, outer, t / 2.0], [0.0, 0.0, t / 2.0]),
            box_geom(
                "wall_px",
                [t / 2.0, outer, h / 2.0],
                [a + t / 2.0, 0.0, h / 2.0],
            ),
            box_geom(
                "wall_nx",
                [t / 2.0, outer, h / 2.0],
                [-a - t / 2.0, 0.0, h / 2.0],
            ),
            box_geom(
                "wall_py",
                [a, t / 2.0, h / 2.0],
                [0.0, a + t / 2.0, h / 2.0],
            ),
            box_geom(
                "wall_ny",
                [a, t / 2.0, h / 2.0],
                [0.0, -a - t / 2.0, h / 2.0],
            ),
        ];
        format!(
            "<body name=\"container\" pos=\"{} {} {}\">\n      {}\n    </body>",
            self.center_xy[0],
            self.center_xy[1],
            TABLE_TOP_Z,
            geoms.join("\n      ")
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inside_means_within_walls_and_below_rim() {
        let c = ContainerSpec::default();
        let [x, y] = c.center_xy;
        assert!(c.contains([x, y, TABLE_TOP_Z + 0.05]));
        assert!(!c.contains([x + 0.09, y, TABLE_TOP_Z + 0.05]));
        assert!(!c.contains([x, y, c.rim_z() + 0.01]));
    }

    #[test]
    fn mjcf_has_floor_and_four_walls() {
        let xml = ContainerSpec::default().body_mjcf();
        assert_eq!(xml.matches("<geom").count(), 5);
        assert!(xml.starts_with("<body name=\"container\""));
    }
}
