//! Offscreen pictures of a scene through MuJoCo's OpenGL renderer on EGL.
//!
//! On a machine without a GPU, Mesa's software EGL device renders (Debian:
//! libegl1, libegl-mesa0, libgl1-mesa-dri; `scripts/setup.sh` installs them).

use std::path::Path;

use mujoco_rs::prelude::{MjtGeom, MjtObjBase, MjvCamera};
use mujoco_rs::renderer::MjRenderer;

use super::{Data, Scene, SceneError};

/// The named cameras of a composed scene, all aimed at the object's spot.
pub const CAMERAS: [&str; 4] = ["front", "side", "top", "closeup"];

/// An RGB picture, rows top to bottom, 3 bytes a pixel.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    /// Width \[px\].
    pub width: u32,
    /// Height \[px\].
    pub height: u32,
    /// `width × height × 3` bytes.
    pub rgb: Vec<u8>,
}

impl Image {
    /// Writes the picture as a PNG file, atomically ([`crate::files::write_atomic`]).
    pub fn save_png(&self, path: &Path) -> Result<(), SceneError> {
        Ok(crate::files::write_atomic(path, |w| {
            let mut encoder = png::Encoder::new(w, self.width, self.height);
            encoder.set_color(png::ColorType::Rgb);
            encoder.set_depth(png::BitDepth::Eight);
            let mut writer = encoder.write_header().map_err(std::io::Error::other)?;
            writer
                .write_image_data(&self.rgb)
                .map_err(std::io::Error::other)?;
            writer.finish().map_err(std::io::Error::other)
        })?)
    }
}

/// A marker drawn into a picture (not part of the model): a sphere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Marker {
    /// Centre, world frame \[m\].
    pub position: [f64; 3],
    /// Radius \[m\].
    pub radius: f64,
    /// Colour, RGBA in 0–1.
    pub rgba: [f32; 4],
}

/// Largest picture of any model \[px\], whatever its `offwidth × offheight`.
pub const MAX_PICTURE: (u32, u32) = (4096, 4096);

/// Most markers one picture can hold.
const MAX_MARKERS: usize = 64;

/// An offscreen renderer for one scene's model.
pub struct Renderer {
    inner: MjRenderer,
    cameras: Vec<String>,
    width: u32,
    height: u32,
}

impl Renderer {
    /// Opens an EGL context and a `width × height` offscreen buffer (at most the
    /// model's `offwidth × offheight`, 1280 × 960 for composed scenes, and at most
    /// [`MAX_PICTURE`]).
    pub fn new(scene: &Scene, width: u32, height: u32) -> Result<Self, SceneError> {
        let global = &scene.model().vis().global;
        let (max_w, max_h) = (
            (global.offwidth.max(0) as u32).min(MAX_PICTURE.0),
            (global.offheight.max(0) as u32).min(MAX_PICTURE.1),
        );
        if width == 0 || height == 0 || width > max_w || height > max_h {
            return Err(SceneError::Render(format!(
                "picture size {width}×{height} must be between 1×1 and {max_w}×{max_h}"
            )));
        }
        let inner = MjRenderer::builder()
            .width(width)
            .height(height)
            .num_visual_user_geom(MAX_MARKERS as u32)
            .build(scene.model())
            .map_err(|e| {
                SceneError::Render(format!(
                    "could not open an offscreen OpenGL context through EGL ({e}); \
                     install libegl1 libegl-mesa0 libgl1-mesa-dri (scripts/setup.sh does)"
                ))
            })?;
        Ok(Self {
            inner,
            cameras: scene.camera_names(),
            width,
            height,
        })
    }

    /// Renders `data` as seen from the model's camera `camera`.
    pub fn render(&mut self, data: &mut Data, camera: &str) -> Result<Image, SceneError> {
        self.render_with_markers(data, camera, &[])
    }

    /// Renders `data` from `camera` with `markers` drawn in (at most 64).
    pub fn render_with_markers(
        &mut self,
        data: &mut Data,
        camera: &str,
        markers: &[Marker],
    ) -> Result<Image, SceneError> {
        let id = data
            .model()
            .name_to_id(MjtObjBase::mjOBJ_CAMERA, camera)
            .ok_or_else(|| SceneError::UnknownCamera {
                name: camera.to_string(),
                valid: self.cameras.join(", "),
            })?;
        self.inner.set_camera(MjvCamera::new_fixed(id));
        let user = self.inner.user_scene_mut();
        user.clear_geom();
        for m in markers.iter().take(MAX_MARKERS) {
            // SAFETY: the geom uses no material, texture or flex/skin object
            // (mjv_initGeom sets matid = texid = -1), so no index can go out of bounds.
            unsafe {
                user.try_create_geom(
                    MjtGeom::mjGEOM_SPHERE,
                    Some([m.radius, 0.0, 0.0]),
                    Some(m.position),
                    None,
                    Some(m.rgba),
                )
            }
            .map_err(|e| SceneError::Render(e.to_string()))?;
        }
        let to_err = |e: mujoco_rs::prelude::RendererError| SceneError::Render(e.to_string());
        self.inner.sync_data(data).map_err(to_err)?;
        self.inner.render().map_err(to_err)?;
        let rgb = self
            .inner
            .rgb_flat()
            .ok_or(SceneError::Internal("renderer has no RGB buffer"))?
            .to_vec();
        Ok(Image {
            width: self.width,
            height: self.height,
            rgb,
        })
    }
}
